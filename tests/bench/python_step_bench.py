#!/usr/bin/env python3
"""Cost of one env step from Python against the same steps in C++ (docs/design.md §13).

    PYTHONPATH=build/python python3 tests/bench/python_step_bench.py [RUN_DIR] [--cycles N]

The actions are the greedy policy's of one evaluation cycle of RUN_DIR (default
assets/reference_run), replayed N times: each time a reset and a completed cycle. The Python side
is a loop of gaitlab.Env.step (a float32 observation, the reward, the flags and the info dict per
step); the C++ side runs the same resets and TrackingEnv::Step calls without Python in between
(Env._core.steps_in_cpp). Both report the best of several repetitions, per step.
"""

import argparse
import pathlib
import time

import numpy as np

import gaitlab

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


def one_cycle_of_actions(env, policy):
    obs, _ = env.reset()
    actions = []
    while True:
        actions.append(policy(obs))
        obs, _, terminated, truncated, info = env.step(actions[-1])
        if terminated or truncated:
            if not info["cycle_completed"]:
                raise SystemExit("the policy does not complete a cycle: pick another run")
            return actions


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir", nargs="?", default=SOURCE_DIR / "assets/reference_run")
    p.add_argument("--cycles", type=int, default=50, help="cycles per repetition")
    p.add_argument("--repetitions", type=int, default=5)
    args = p.parse_args()

    env = gaitlab.Env(pathlib.Path(args.run_dir) / "config.yaml")
    cycle = one_cycle_of_actions(env, gaitlab.Policy(args.run_dir))
    actions = np.array(cycle * args.cycles, dtype=np.int32)
    steps = len(actions)

    def python_side():
        env.reset()
        for a in actions.tolist():
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()

    def cpp_side():
        env._core.steps_in_cpp(actions)

    def best_of(f):
        times = []
        for _ in range(args.repetitions):
            t0 = time.perf_counter()
            f()
            times.append(time.perf_counter() - t0)
        return min(times) / steps * 1e6

    python_us, cpp_us = best_of(python_side), best_of(cpp_side)
    print(f"{steps} steps ({args.cycles} cycles of {len(cycle)}, a reset each), best of "
          f"{args.repetitions}:")
    print(f"  C++ step     {cpp_us:8.2f} us")
    print(f"  Python step  {python_us:8.2f} us   ({python_us / cpp_us:.2f} x C++, "
          f"+{python_us - cpp_us:.2f} us)")


if __name__ == "__main__":
    main()
