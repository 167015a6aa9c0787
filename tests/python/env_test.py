"""gaitlab.Env: the Gymnasium conventions over the C++ TrackingEnv (docs/design.md §14)."""

import unittest

import numpy as np

import gaitlab
from fixture import QUICKSTART, REFERENCE_RUN

try:
    import gymnasium
    from gymnasium.utils.env_checker import check_env
except ImportError:
    gymnasium = None

# Action indices of the quick start's 3 levels per joint (a = 9·l1 + 3·l2 + l3, level 1 = 0 rad/s).
HOLD = 13
ALL_FORWARD = 26  # along the gait's swing: it leaves the path slowly and times out
ALL_BACK = 0  # away from the gait: too far within 20 steps


def run_episode(env, actions, seed=None):
    """Observations and rewards of one episode under a fixed action sequence (cycled)."""
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for k in range(100000):
        obs, reward, terminated, truncated, _ = env.step(actions[k % len(actions)])
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            return np.array(observations), np.array(rewards)
    raise AssertionError("the episode did not end")


class ShapesTest(unittest.TestCase):
    def setUp(self):
        self.env = gaitlab.Env(QUICKSTART)

    def test_reset_gives_a_float32_observation_of_the_state_size(self):
        obs, info = self.env.reset()
        # The quick start's state: the paper's 5 values and the 3 joint speeds.
        self.assertEqual(self.env.state_size, 8)
        self.assertEqual(obs.shape, (8,))
        self.assertEqual(obs.dtype, np.float32)
        self.assertEqual(self.env.observation_space.shape, (8,))
        self.assertEqual(self.env.observation_space.dtype, np.float32)
        self.assertTrue(self.env.observation_space.contains(obs))
        self.assertEqual(info["point"], 1)
        self.assertEqual(info["cycle"], 0)
        # At the home posture the endpoint is on gait point 0, the state's distance its way to 1.
        # The state reads the measured angles, through the protocol's 16 bits (3.8e-4 rad a step
        # over ±12.5 rad): half a step at each joint moves the endpoint by at most 0.2 mm.
        distance_scale_m = self.env.config["state.distance_scale_m"]
        self.assertAlmostEqual(
            obs[1] * distance_scale_m,
            np.linalg.norm(info["target_W_m"] - info["endpoint_W_m"]), delta=2e-4)

    def test_step_returns_gymnasium_five_tuple(self):
        self.env.reset()
        obs, reward, terminated, truncated, info = self.env.step(ALL_FORWARD)
        self.assertEqual(obs.shape, (8,))
        self.assertEqual(obs.dtype, np.float32)
        self.assertIsInstance(reward, float)
        self.assertIsInstance(terminated, bool)
        self.assertIsInstance(truncated, bool)
        self.assertEqual(info["tau_nm"].shape, (3,))
        self.assertEqual(info["tau_nm"].dtype, np.float64)
        self.assertEqual(info["endpoint_W_m"].shape, (2,))
        self.assertIn(info["fail_cause"], {"none", "interference", "too_far", "ramp", "timeout"})
        for key in ("reached", "cycle_completed", "torque_diff_nm", "distance_m", "path_err_m",
                    "point", "cycle", "step", "ramp_appeared"):
            self.assertIn(key, info)
        # The reward's terms, as eval.csv's reward_* columns, make up the reward.
        terms = [k for k in info if k.startswith("reward_")]
        self.assertEqual(terms, ["reward_reach", "reward_progress", "reward_step", "reward_fail",
                                 "reward_torque_balance", "reward_path",
                                 "reward_foot_angle"])
        self.assertAlmostEqual(sum(info[k] for k in terms), reward, places=12)
        self.assertEqual(info["reward_step"], self.env.config["reward.step"])
        # The speeds in the state follow the command: the AK80-9's soft gains take about a second
        # to settle, so after five steps every joint turns forward, faster than after one, and
        # not past the command (one velocity step, 0.024 rad/s, of quantisation aside).
        first = obs[5:].copy()
        for _ in range(4):
            obs = self.env.step(ALL_FORWARD)[0]
        speeds = obs[5:] * self.env.config["state.velocity_scale_rad_s"]
        command = self.env.decode_action(ALL_FORWARD)
        self.assertTrue(np.all(speeds > 0), speeds)
        self.assertTrue(np.all(obs[5:] >= first), (first, obs[5:]))
        self.assertTrue(np.all(speeds <= command + 0.025), speeds)

    def test_every_step_gives_a_new_array(self):
        self.env.reset()
        first = self.env.step(ALL_FORWARD)[0]
        kept = first.copy()
        second = self.env.step(ALL_FORWARD)[0]
        np.testing.assert_array_equal(first, kept)
        self.assertFalse(np.array_equal(first, second))

    def test_action_space_matches_the_levels(self):
        self.assertEqual(self.env.action_space.n, 27)
        np.testing.assert_allclose(self.env.decode_action(ALL_FORWARD), [0.3, 0.3, 0.3])
        np.testing.assert_allclose(self.env.decode_action(HOLD), [0.0, 0.0, 0.0])
        np.testing.assert_allclose(self.env.decode_action(1), [-0.3, -0.3, 0.0])

    def test_numpy_integer_actions_are_accepted(self):
        self.env.reset()
        self.env.step(np.int64(HOLD))
        self.env.step(self.env.action_space.sample())

    def test_bad_actions_raise(self):
        self.env.reset()
        with self.assertRaisesRegex(ValueError, r"action 27 is not in \[0, 27\)"):
            self.env.step(27)
        with self.assertRaises(ValueError):
            self.env.step(-1)
        with self.assertRaises(TypeError):
            self.env.step(1.5)

    def test_actions_are_taken_strictly(self):
        # A float (NumPy's too) or a bool is not an action index; nor is anything out of range,
        # however large (a cast would wrap it into range).
        self.env.reset()
        for bad in (np.float32(2.9), np.float64(2.0), 2.0, True, False, np.bool_(True), "3",
                    None, [3], np.array([3])):
            with self.assertRaises(TypeError, msg=repr(bad)):
                self.env.step(bad)
            with self.assertRaises(TypeError, msg=repr(bad)):
                self.env.decode_action(bad)
        for bad in (2**40, -2**40, 2**64, np.int64(2**40), np.uint64(2**63), 27, -1):
            with self.assertRaises(ValueError, msg=repr(bad)):
                self.env.step(bad)
        # What is an integer goes: Python and NumPy integers, a 0-d integer array.
        for good in (HOLD, np.int32(HOLD), np.uint8(HOLD), np.array(HOLD)):
            self.env.step(good)

    def test_steps_in_cpp_takes_integer_arrays_only(self):
        core = self.env._core
        for bad in (np.array([2**40]), np.array([2**32 + HOLD]), np.array([-1]),
                    np.array([2**64 - 1], dtype=np.uint64), np.array([27])):
            with self.assertRaises(ValueError, msg=repr(bad)):
                core.steps_in_cpp(bad)
        for bad in (np.array([2.9]), np.array([True])):
            with self.assertRaises(TypeError, msg=repr(bad)):
                core.steps_in_cpp(bad)
        self.assertEqual(core.steps_in_cpp(np.array([HOLD, 0, 26], dtype=np.int16)), 3)

    def test_overrides_are_a_dict_or_a_list_of_strings(self):
        for bad in ("dqn.lr=0.1", b"dqn.lr=0.1", 5, ["dqn.lr=0.1", 3], {1: 2}):
            with self.assertRaises(TypeError, msg=repr(bad)):
                gaitlab.Env(QUICKSTART, overrides=bad)
        env = gaitlab.Env(QUICKSTART, overrides=("dqn.lr=0.125",))
        self.assertEqual(env.config["dqn.lr"], 0.125)

    def test_yaml_alias_cycles_in_overrides_raise(self):
        # A cycle killed the interpreter (SIGSEGV); a deep nesting too.
        for value in ("&a [*a]", "&m {k: *m}", "[" * 100 + "]" * 100):
            with self.assertRaises(gaitlab.ConfigError, msg=value):
                gaitlab.Env(QUICKSTART, overrides=[f"actions.levels_rad_s={value}"])

    def test_a_ramp_below_box2ds_tolerance_raises(self):
        # Box2D aborted the interpreter building a degenerate ramp.
        with self.assertRaisesRegex(gaitlab.ConfigError, "terrain.ramp_height_m"):
            gaitlab.Env(QUICKSTART, overrides={"terrain.ramp_height_m": 1e-6})

    def test_step_needs_a_running_episode(self):
        with self.assertRaisesRegex(RuntimeError, "reset"):
            self.env.step(HOLD)
        run_episode(self.env, [HOLD])
        with self.assertRaisesRegex(RuntimeError, "reset"):
            self.env.step(HOLD)
        with self.assertRaisesRegex(ValueError, "completed a cycle"):
            self.env.reset(options={"next_cycle": True})

    def test_unknown_reset_option_raises(self):
        with self.assertRaisesRegex(ValueError, "unknown options"):
            self.env.reset(options={"next_cycel": True})

    def test_config_holds_the_overrides_typed(self):
        env = gaitlab.Env(QUICKSTART, overrides={"load.mass_kg": 4, "dqn.hidden": [32, 16],
                                                 "state.include_velocities": False})
        config = env.config
        self.assertEqual(config["load.mass_kg"], 4.0)
        self.assertEqual(config["dqn.hidden"], [32, 16])
        self.assertIs(config["state.include_velocities"], False)
        self.assertEqual(config["dqn.epsilon_decay"], "linear")
        self.assertEqual(config["train.max_attempts"], 300)  # from the file
        self.assertEqual(config["actions.levels_rad_s"], [-0.3, 0.0, 0.3])
        self.assertEqual(env.state_size, 5)
        self.assertIn("mass_kg: 4", env.config_yaml())

    def test_defaults_without_a_file(self):
        env = gaitlab.Env()
        self.assertEqual(env.name, "defaults")
        self.assertEqual(env.num_actions, 27)
        self.assertEqual(env.state_size, 5)

    def test_close_releases_the_env(self):
        self.env.reset()
        self.env.close()
        with self.assertRaisesRegex(RuntimeError, "closed"):
            self.env.reset()

    def test_render_draws_the_limb_where_it_is(self):
        self.env.reset()
        start = self.env.render()
        self.assertEqual(start.dtype, np.uint8)
        self.assertEqual(start.ndim, 3)
        self.assertEqual(start.shape[2], 3)
        self.assertEqual(start.shape[:2], (self.env.config["render.video_height_px"],
                                           self.env.config["render.video_width_px"]))
        self.assertGreater(len(np.unique(start.reshape(-1, 3), axis=0)), 10)
        for _ in range(30):
            self.env.step(ALL_FORWARD)
        moved = self.env.render()
        self.assertEqual(moved.shape, start.shape)
        self.assertGreater(np.mean(np.any(moved != start, axis=2)), 1e-3)


class ErrorsTest(unittest.TestCase):
    def test_a_bad_key_raises_with_its_name(self):
        with self.assertRaises(gaitlab.ConfigError) as caught:
            gaitlab.Env(QUICKSTART, overrides={"dqn.lrr": 1e-3})
        self.assertEqual(caught.exception.key, "dqn.lrr")
        self.assertIn("key 'dqn.lrr'", str(caught.exception))
        self.assertIn("did you mean 'dqn.lr'", str(caught.exception))
        self.assertIsInstance(caught.exception, ValueError)

    def test_a_bad_value_raises_with_its_key_and_range(self):
        with self.assertRaises(gaitlab.ConfigError) as caught:
            gaitlab.Env(QUICKSTART, overrides=["load.mass_kg=-1"])
        self.assertEqual(caught.exception.key, "load.mass_kg")
        self.assertIn("key 'load.mass_kg'", str(caught.exception))
        self.assertIn("-1", str(caught.exception))

    def test_every_mistake_is_listed(self):
        with self.assertRaises(gaitlab.ConfigError) as caught:
            gaitlab.Env(QUICKSTART, overrides={"dqn.lrr": 1, "load.mass_kg": -1})
        self.assertEqual(sorted(i[2] for i in caught.exception.issues),
                         ["dqn.lrr", "load.mass_kg"])

    def test_a_missing_file_names_it(self):
        with self.assertRaises(gaitlab.ConfigError) as caught:
            gaitlab.Env("no/such/experiment.yaml")
        self.assertIn("no/such/experiment.yaml", caught.exception.file)

    def test_a_sweep_needs_its_keys_given(self):
        sweep = QUICKSTART.parent / "paper/fig3_cycloid.yaml"
        with self.assertRaisesRegex(ValueError, r"sweep of \d+ variants over seed"):
            gaitlab.Env(sweep)
        self.assertEqual(gaitlab.Env(sweep, overrides={"seed": 2}).config["seed"], 2)


class EpisodeEndTest(unittest.TestCase):
    def setUp(self):
        self.env = gaitlab.Env(QUICKSTART)

    def test_holding_still_times_out_as_a_truncation(self):
        self.env.reset()
        max_steps = self.env.config["task.max_steps_per_point"]
        for k in range(1, max_steps + 1):
            _, _, terminated, truncated, info = self.env.step(HOLD)
            if terminated or truncated:
                break
        self.assertEqual(k, max_steps)
        self.assertTrue(truncated)
        self.assertFalse(terminated)
        self.assertEqual(info["fail_cause"], "timeout")
        self.assertFalse(info["cycle_completed"])

    def test_running_away_from_the_gait_terminates(self):
        self.env.reset()
        for _ in range(self.env.config["task.max_steps_per_point"]):
            _, reward, terminated, truncated, info = self.env.step(ALL_BACK)
            if terminated or truncated:
                break
        self.assertTrue(terminated)
        self.assertFalse(truncated)
        self.assertEqual(info["fail_cause"], "too_far")
        self.assertGreater(info["path_err_m"], self.env.config["task.fail_distance_m"])
        # The failure's cost is in the step's reward.
        self.assertLessEqual(reward, self.env.config["reward.fail"])


class SeedingTest(unittest.TestCase):
    """The generator draws the ramp: with a ramp in every cycle, the seed decides the episode."""

    def setUp(self):
        self.policy = gaitlab.Policy(REFERENCE_RUN)
        self.overrides = {"ramp.enabled": True, "ramp.appear_probability": 1.0}

    def greedy_episode(self, env, seed):
        obs, _ = env.reset(seed=seed)
        observations, ramp_appeared = [obs], False
        while True:
            obs, _, terminated, truncated, info = env.step(self.policy(obs))
            observations.append(obs)
            ramp_appeared |= info["ramp_appeared"]
            if terminated or truncated:
                return np.array(observations), ramp_appeared

    def test_the_same_seed_gives_the_same_episode(self):
        env = gaitlab.Env(REFERENCE_RUN / "config.yaml", overrides=self.overrides)
        first, _ = self.greedy_episode(env, 7)
        self.greedy_episode(env, 8)  # the generator moves on...
        again, _ = self.greedy_episode(env, 7)  # ...and the seed puts it back
        fresh, _ = self.greedy_episode(
            gaitlab.Env(REFERENCE_RUN / "config.yaml", overrides=self.overrides), 7)
        np.testing.assert_array_equal(first, again)
        np.testing.assert_array_equal(first, fresh)

    def test_seeds_place_the_ramp_differently(self):
        env = gaitlab.Env(REFERENCE_RUN / "config.yaml", overrides=self.overrides)
        episodes = [self.greedy_episode(env, seed) for seed in range(1, 7)]
        self.assertTrue(any(ramp for _, ramp in episodes))
        self.assertGreater(len({obs.tobytes() for obs, _ in episodes}), 1)

    def test_fixed_actions_replay_exactly(self):
        env = gaitlab.Env(QUICKSTART)
        rng = np.random.default_rng(3)
        actions = list(rng.integers(27, size=50))
        obs_a, rewards_a = run_episode(env, actions, seed=1)
        obs_b, rewards_b = run_episode(env, actions, seed=1)
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(rewards_a, rewards_b)


@unittest.skipIf(gymnasium is None, "gymnasium is not installed (Debian does not ship it)")
class GymnasiumTest(unittest.TestCase):
    def test_the_env_passes_check_env(self):
        check_env(gaitlab.Env(QUICKSTART), skip_render_check=False)

    def test_the_env_is_registered(self):
        env = gymnasium.make("gaitlab/Tracking-v0", experiment=str(QUICKSTART))
        obs, _ = env.reset(seed=1)
        self.assertEqual(obs.shape, (8,))
        self.assertIsInstance(env.unwrapped, gaitlab.Env)


if __name__ == "__main__":
    unittest.main()
