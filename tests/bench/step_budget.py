#!/usr/bin/python3
"""Where a training step's time goes: a sampling profile of a real run, split by caller.

    tests/bench/step_budget.py [--gaitlab build/app/gaitlab] [EXPERIMENT.yaml] [--seed N]

Runs `gaitlab run EXPERIMENT --no-figures` (default: experiments/quickstart.yaml) under
`perf record --call-graph dwarf` and gives every sample to the first of these callers found on its
stack, in this order: the periodic greedy evaluation, checkpoints, learn (Dqn::Learn), act
(Dqn::Act), remember (Dqn::Remember), the attempt's reset, physics (the limb's control step), reward
(the rest of the environment's step: judging, reward, state), the training loop itself (logging,
accounting); samples outside Train are start-up and the final evaluation. Prints each part's share and its CPU time per
training step (the run's CPU time over its train_steps). Needs linux-perf.
"""

import argparse
import json
import pathlib
import resource
import subprocess
import tempfile

# (part, prefix of a frame's symbol as perf script prints it, without arguments).
PARTS = [
    ("evaluation (periodic, greedy)", "app::EvaluateFresh"),
    ("checkpoints", "agent::Dqn::Save"),
    ("learn", "agent::Dqn::Learn"),
    ("act", "agent::Dqn::Act"),
    ("remember", "agent::Dqn::Remember"),
    ("reset (settle, new world)", "sim2d::TrackingEnv::Reset"),
    ("physics (control step)", "sim2d::SimLimb::Impl::ControlStep"),
    ("reward, judging, state", "sim2d::TrackingEnv::Step"),
    ("training loop, logging", "app::Train"),
]
OUTSIDE = "start-up, final evaluation, figures"


def classify(frames):
    # A part's marker anywhere on the stack claims the sample, checked in PARTS order so that e.g.
    # physics inside an evaluation counts as evaluation.
    for part, marker in PARTS:
        if any(f.startswith(marker) for f in frames):
            return part
    return OUTSIDE


def main():
    root = pathlib.Path(__file__).resolve().parents[2]
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("experiment", nargs="?", default=str(root / "experiments/quickstart.yaml"))
    p.add_argument("--gaitlab", default=str(root / "build/app/gaitlab"))
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--frequency", type=int, default=1000, help="samples per second")
    p.add_argument("--stack-bytes", type=int, default=16384,
                   help="stack copied per sample for unwinding; up to 65528 for code that keeps "
                        "large buffers on the stack (Eigen's GEMM does)")
    args = p.parse_args()

    run = [args.gaitlab, "run", args.experiment, "--seed", str(args.seed), "--no-figures"]
    with tempfile.TemporaryDirectory() as tmp:
        # The CPU time from a run on its own (perf's stack copies would add to it), the shares
        # from the same run under perf.
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
        subprocess.run(run + ["--out", f"{tmp}/plain"], check=True, **quiet)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        data = f"{tmp}/perf.data"
        subprocess.run(["perf", "record", "-q", "-F", str(args.frequency), "--call-graph",
                        f"dwarf,{args.stack_bytes}", "-o", data] + run + ["--out", f"{tmp}/profiled"],
                       check=True, **quiet)
        summary = next(pathlib.Path(f"{tmp}/plain").glob("*/summary.json"))
        steps = json.loads(summary.read_text())["train_steps"]
        name = summary.parent.name
        script = subprocess.run(["perf", "script", "-i", data, "-F", "comm,ip,sym"],
                                check=True, capture_output=True, text=True).stdout

    counts = {part: 0 for part, _ in PARTS}
    counts[OUTSIDE] = 0
    for block in script.split("\n\n"):
        lines = [line.strip() for line in block.splitlines() if line.strip()]
        if not lines or not lines[0].startswith("gaitlab"):
            continue
        # A frame line is "ADDRESS SYMBOL".
        counts[classify([line.partition(" ")[2] for line in lines[1:]])] += 1
    total = sum(counts.values())
    cpu_s = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    print(f"{name}, seed {args.seed}: {steps} training steps, {cpu_s:.1f} s CPU, {total} samples")
    print(f"{'part':<40}{'share':>8}{'µs/step':>10}")
    for part, n in counts.items():
        print(f"{part:<40}{100 * n / total:>7.1f}%{1e6 * cpu_s * n / total / steps:>10.1f}")
    print(f"{'all':<40}{100:>7.1f}%{1e6 * cpu_s / steps:>10.1f}")


if __name__ == "__main__":
    main()
