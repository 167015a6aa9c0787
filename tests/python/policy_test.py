"""gaitlab.Policy and the evaluation from Python against the gaitlab binary's own evaluation."""

import csv
import json
import shutil
import subprocess
import tempfile
import unittest
import pathlib

import numpy as np

import gaitlab
from fixture import GAITLAB_BIN, QUICKSTART, REFERENCE_RUN

CYCLES = 3


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def python_greedy_rollout(env, policy, cycles):
    """The evaluation's protocol from Python: cycles chained while they complete, a reset after a
    failure. One record per step."""
    steps = []
    obs, _ = env.reset()
    for cycle in range(cycles):
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs))
            steps.append((cycle, info, terminated or truncated))
            if terminated or truncated:
                break
        if cycle + 1 < cycles:
            obs, _ = env.reset(options={"next_cycle": True}) if info["cycle_completed"] \
                else env.reset()
    return steps


class PolicyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        # The C++ side at test time: `gaitlab eval` of a copy of the reference run (it writes
        # into the folder), so the test holds whatever the reference run is.
        cls.tmp = tempfile.TemporaryDirectory()
        cls.run_dir = pathlib.Path(cls.tmp.name) / "reference_run"
        shutil.copytree(REFERENCE_RUN, cls.run_dir)
        subprocess.run([str(GAITLAB_BIN), "eval", str(cls.run_dir), "--cycles", str(CYCLES),
                        "--no-figures"], check=True, capture_output=True)
        cls.eval_rows = read_csv(cls.run_dir / "eval.csv")
        with open(cls.run_dir / "summary.json") as f:
            cls.summary = json.load(f)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_policy_replays_gaitlab_eval_step_for_step(self):
        env = gaitlab.Env(self.run_dir / "config.yaml")
        steps = python_greedy_rollout(env, gaitlab.Policy(self.run_dir), CYCLES)
        self.assertEqual(len(steps), len(self.eval_rows))
        self.assertEqual(len(steps), self.summary["eval_steps"])
        for (cycle, info, done), row in zip(steps, self.eval_rows):
            where = f"cycle {row['cycle']} step {row['step']}"
            self.assertEqual(cycle, int(row["cycle"]), where)
            self.assertEqual(info["step"], int(row["step"]), where)
            self.assertEqual(info["point"], int(row["point"]), where)
            self.assertEqual(info["reached"], row["reached"] == "1", where)
            self.assertEqual(done, row["done"] == "1", where)
            self.assertEqual(info["fail_cause"], row["fail_cause"], where)
            # eval.csv holds 9 significant digits.
            np.testing.assert_allclose(info["endpoint_W_m"],
                                       [float(row["ee_x_m"]), float(row["ee_y_m"])],
                                       rtol=2e-8, atol=1e-12, err_msg=where)
            np.testing.assert_allclose(info["tau_nm"],
                                       [float(row[f"tau{j}_nm"]) for j in (1, 2, 3)],
                                       rtol=2e-8, atol=1e-9, err_msg=where)
            self.assertAlmostEqual(info["path_err_m"], float(row["path_err_m"]), delta=1e-11)

    def test_evaluate_gives_gaitlab_eval_metrics(self):
        env = gaitlab.Env(self.run_dir / "config.yaml")
        metrics = env.evaluate(gaitlab.Policy(self.run_dir), cycles=CYCLES)
        self.assertEqual(metrics["completed"], round(metrics["completion_rate"] * metrics["eval_cycles"]))
        del metrics["completed"]
        self.assertIn("torque_ripple_nm", metrics)
        self.assertEqual(metrics, {key: self.summary[key] for key in metrics})

    def test_write_run_leaves_a_folder_gaitlab_compare_reads(self):
        env = gaitlab.Env(self.run_dir / "config.yaml", overrides={"name": "from_python"})
        out = pathlib.Path(self.tmp.name) / "from_python"
        training = {"cycles_to_converge": 12, "train_cycles": 40, "learner": "test"}
        metrics = env.write_run(out, gaitlab.Policy(self.run_dir), training=training, cycles=CYCLES,
                                figures=False)
        with open(out / "summary.json") as f:
            summary = json.load(f)
        self.assertEqual(summary["name"], "from_python")
        self.assertEqual(summary["cycles_to_converge"], 12)
        self.assertEqual(summary["learner"], "test")
        self.assertEqual(summary["train_steps"], 0)  # a training key left out keeps its default
        self.assertEqual(summary["tracking_rms_mm"], self.summary["tracking_rms_mm"])
        self.assertEqual(metrics["completion_rate"], summary["completion_rate"])
        self.assertEqual(len(read_csv(out / "eval.csv")), len(self.eval_rows))
        # config.yaml is the resolved experiment: it loads back to the same env.
        # (NaN marks a key that follows another, load.model_mass_kg: NaN equals nothing, so compare
        # those by name.)
        reloaded = gaitlab.Env(out / "config.yaml").config
        nan = lambda v: isinstance(v, float) and v != v
        self.assertEqual({k for k, v in reloaded.items() if nan(v)},
                         {k for k, v in env.config.items() if nan(v)})
        self.assertEqual({k: v for k, v in reloaded.items() if not nan(v)},
                         {k: v for k, v in env.config.items() if not nan(v)})
        table = pathlib.Path(self.tmp.name) / "table"
        subprocess.run([str(GAITLAB_BIN), "compare", str(self.run_dir), str(out), "--by", "name",
                        "--out", str(table), "--no-figures"], check=True, capture_output=True)
        groups = {row["group"] for row in read_csv(table / "table.csv")}
        self.assertEqual(groups, {"name=quickstart", "name=from_python"})

    def test_layers_compute_the_q_values(self):
        policy = gaitlab.Policy(self.run_dir)
        layers = policy.layers()
        self.assertEqual([w.shape for w, _ in layers],
                         [(h, i) for i, h in zip([policy.state_dim] + policy.hidden,
                                                 policy.hidden + [policy.num_actions])])
        obs, _ = gaitlab.Env(self.run_dir / "config.yaml").reset()
        x = obs.astype(np.float64)
        for k, (w, b) in enumerate(layers):
            x = w @ x + b
            if k + 1 < len(layers):
                x = np.maximum(x, 0.0)
        np.testing.assert_allclose(x, policy.q_values(obs), rtol=1e-5, atol=1e-5)
        self.assertEqual(int(np.argmax(x)), policy(obs))

    def test_a_wrong_observation_raises(self):
        policy = gaitlab.Policy(self.run_dir)
        for bad in (np.nan, np.inf, -np.inf):
            obs = np.zeros(8, dtype=np.float32)
            obs[3] = bad
            with self.assertRaisesRegex(ValueError, "element 3"):
                policy(obs)
            with self.assertRaisesRegex(ValueError, "finite"):
                policy.q_values(obs)
        with self.assertRaisesRegex(ValueError, r"shape \(5,\).*\(8,\)"):
            policy(np.zeros(5, dtype=np.float32))
        with self.assertRaises(ValueError):
            policy(np.zeros((1, 8), dtype=np.float32))

    def test_a_policy_for_another_experiment_is_refused(self):
        run = pathlib.Path(self.tmp.name) / "mismatch"
        shutil.copytree(REFERENCE_RUN, run)
        # The policy takes 8 state values; without the joint speeds the experiment has 5.
        text = pathlib.Path(QUICKSTART).read_text()
        (run / "config.yaml").write_text(
            text.replace("include_velocities: true", "include_velocities: false"))
        with self.assertRaisesRegex(ValueError, "trained for another experiment"):
            gaitlab.Policy(run)

    def test_a_missing_checkpoint_names_the_file(self):
        with self.assertRaises(gaitlab.CheckpointError) as caught:
            gaitlab.Policy(pathlib.Path(self.tmp.name) / "nowhere")
        self.assertIn("nowhere/policy.ckpt", str(caught.exception))


if __name__ == "__main__":
    unittest.main()
