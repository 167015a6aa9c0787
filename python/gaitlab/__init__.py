"""gaitlab from Python: the three-link limb's gait-tracking task behind Gymnasium's API.

    import gaitlab
    env = gaitlab.Env("experiments/quickstart.yaml", overrides={"load.mass_kg": 4})
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Everything runs in gaitlab's C++ (the extension ``gaitlab._core``): the experiment file and its
``--set`` overrides as the command line loads them, the Box2D limb and the tracking env, the greedy
evaluation and the run folder. docs/design.md §14 describes the module.

- ``Env``: one experiment's env. ``reset(seed=None, options=None) -> (obs, info)``,
  ``step(action) -> (obs, reward, terminated, truncated, info)``, ``render()`` (an RGB array, the
  rollout video's frame), ``close()``. ``terminated``: a failure other than a timeout (the learner
  must not bootstrap); ``truncated``: a timeout or a completed cycle (the gait goes on).
- ``Policy(run_dir)``: the greedy policy of a C++ run's ``policy.ckpt``; ``policy(obs) -> action``.
- ``ConfigError`` (a ``ValueError``) names the file, line and key of a bad experiment.

If ``gymnasium`` is importable, ``Env`` is a ``gymnasium.Env`` with ``gymnasium.spaces``, and
``gymnasium.make("gaitlab/Tracking-v0", experiment=...)`` builds one; without it the spaces are the
small ``Box`` and ``Discrete`` below, with the same attributes.
"""

import json

import numpy as np

from gaitlab._core import CheckpointError, ConfigError, Policy, __version__, derive_seed
from gaitlab import _core

try:
    import gymnasium
except ImportError:
    gymnasium = None

__all__ = ["Env", "Policy", "ConfigError", "CheckpointError", "derive_seed", "Box", "Discrete"]


class Box:
    """A box in R^n (``gymnasium.spaces.Box``'s attributes, for when gymnasium is absent)."""

    def __init__(self, low, high, shape, dtype):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and x.dtype == self.dtype
                and bool(np.all(x >= self.low) and np.all(x <= self.high)))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Discrete:
    """The actions 0 … n−1 (``gymnasium.spaces.Discrete``'s attributes, for when it is absent)."""

    def __init__(self, n, seed=None):
        self.n = int(n)
        self.start = 0
        self.shape = ()
        self.dtype = np.dtype(np.int64)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        return np.int64(self._rng.integers(self.n))

    def contains(self, x):
        return np.issubdtype(np.asarray(x).dtype, np.integer) and 0 <= int(x) < self.n

    def __repr__(self):
        return f"Discrete({self.n})"


def _override_text(key, value):
    """KEY=VALUE as the command line's --set takes it (VALUE is YAML)."""
    if isinstance(value, (bool, np.bool_)):
        text = "true" if value else "false"
    elif isinstance(value, (list, tuple, np.ndarray)):
        text = json.dumps([v.item() if isinstance(v, np.generic) else v for v in value])
    elif isinstance(value, np.generic):
        text = str(value.item())
    else:
        text = str(value)
    return f"{key}={text}"


def _override_texts(overrides):
    """The --set texts of ``overrides``: None, a dict of keys to values, or a list or tuple of
    "KEY=VALUE" strings. A string alone is refused (it would be read one character at a time)."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        for key in overrides:
            if not isinstance(key, str):
                raise TypeError(f"overrides: key {key!r} is not a string (keys are dotted names "
                                "such as 'dqn.lr')")
        return [_override_text(k, v) for k, v in overrides.items()]
    if isinstance(overrides, (list, tuple)):
        for text in overrides:
            if not isinstance(text, str):
                raise TypeError(f"overrides: {text!r} is not a 'KEY=VALUE' string")
        return list(overrides)
    raise TypeError(f"overrides: expected a dict of keys to values or a list of 'KEY=VALUE' "
                    f"strings, got {type(overrides).__name__} {overrides!r:.80}")


_EnvBase = gymnasium.Env if gymnasium is not None else object


class Env(_EnvBase):
    """The gait-tracking task of one experiment (docs/design.md §4) as an environment.

    ``experiment``: an experiment file (a run's ``config.yaml`` works too), or None for the
    defaults. ``overrides``: a dict of keys to values (or a list of ``"KEY=VALUE"`` strings), the
    command line's ``--set``; ``name`` and ``description`` may be set too. A mistake raises
    ``ConfigError`` naming the file, line and key, as ``gaitlab run`` reports it.

    The observation is the env's state as float32 (``observation_space``: shape
    ``(state_size,)``, unbounded, since distances and speeds have no hard limit); the action an
    index into every combination of ``actions.levels_rad_s`` per joint (``action_space``:
    ``Discrete(num_actions)``; ``decode_action(a)`` gives its joint speeds, rad/s). Until a
    ``reset(seed=...)`` the env's generator (the ramp's draws) is at the evaluation seed, so
    ``Env(run/config.yaml)`` and a greedy policy replay ``gaitlab eval`` step for step; a seed
    builds a fresh limb and env with the generator there. ``reset(options={"next_cycle": True})``
    after a completed cycle goes on into the next without re-posing the limb, as the evaluation
    chains cycles.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(self, experiment=None, overrides=None, render_mode=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        sets = _override_texts(overrides)
        self._core = _core.Env("" if experiment is None else str(experiment), sets)
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self._core.control_period_s))
        n = self._core.state_size
        if gymnasium is not None:
            self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (n,), np.float32)
            self.action_space = gymnasium.spaces.Discrete(self._core.num_actions)
        else:
            self.observation_space = Box(-np.inf, np.inf, (n,), np.float32)
            self.action_space = Discrete(self._core.num_actions)

    def reset(self, *, seed=None, options=None):
        """Starts an attempt at the home posture; returns (obs, info)."""
        if gymnasium is not None:
            super().reset(seed=seed)
        options = {} if options is None else dict(options)
        next_cycle = bool(options.pop("next_cycle", False))
        if options:
            raise ValueError(f"reset: unknown options {sorted(options)}; known: ['next_cycle']")
        return self._core.reset(seed, next_cycle)

    def step(self, action):
        """One control step (sim.control_period_s); info has the reach, the failure cause, the
        motor torques (tau_nm, N·m) and where the endpoint and its target are (W, m)."""
        return self._core.step(action)

    def render(self):
        """The rollout video's frame of the last step: an (H, W, 3) uint8 RGB array."""
        return self._core.render()

    def close(self):
        self._core.close()

    def evaluate(self, act, cycles=None):
        """Greedy evaluation of ``act(obs) -> action`` on a fresh limb at the evaluation seed, the
        cycles chained while they complete (eval.cycles by default): the metrics of
        docs/design.md §5, computed by the C++ evaluation, under summary.json's keys (None for
        NaN) and ``completed``, the cycles completed. This env is not touched."""
        return self._core.evaluate(act, cycles)

    def write_run(self, out_dir, act, training=None, cycles=None, figures=True):
        """Writes a run folder as ``gaitlab run`` does after training: config.yaml, then the final
        evaluation of ``act`` (eval.csv, gait.csv, summary.json with ``training``'s keys, and the
        figures, with the learning curve if out_dir/train.csv is there). Returns the metrics."""
        return self._core.write_run(str(out_dir), act, cycles,
                                    "" if training is None else json.dumps(training), figures)

    def decode_action(self, action):
        """The joint speed command of ``action``, rad/s (J1, J2, J3)."""
        return self._core.decode_action(action)

    @property
    def config(self):
        """Every experiment key (dotted) with its value, as ``gaitlab run --list-keys`` names them."""
        return self._core.config()

    def config_yaml(self):
        """The resolved experiment as a run's config.yaml holds it."""
        return self._core.config_yaml()

    name = property(lambda self: self._core.name, doc="the experiment's name")
    description = property(lambda self: self._core.description)
    points_per_cycle = property(lambda self: self._core.points_per_cycle,
                                doc="target points per gait cycle")
    num_actions = property(lambda self: self._core.num_actions)
    state_size = property(lambda self: self._core.state_size)
    control_period_s = property(lambda self: self._core.control_period_s)
    eval_seed = property(lambda self: self._core.eval_seed,
                         doc="the generator's seed of the evaluation (and of this env until "
                             "reset(seed=...))")


if gymnasium is not None:
    gymnasium.register(id="gaitlab/Tracking-v0", entry_point="gaitlab:Env")
