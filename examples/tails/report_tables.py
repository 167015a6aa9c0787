#!/usr/bin/env python3
"""report_tables.py SWEEP_DIR [--gaits GAITS_DIR]: issue 23's per-seed tables (Markdown) of a report sweep
(runs/report/report_ramp): per seed the 200-cycle evaluation, each test-suite condition for the best and the
last policy, the worst seed and the mean of every column, and the IQM over seeds with a 95 % bootstrap
interval (seeds resampled, 10,000 times; one task, so the stratified bootstrap is the plain one)."""
import glob, json, os, random, sys

CONDS = ["nominal", "heavier", "lighter", "latency", "noise", "ramp"]


def iqm(v):
    v = sorted(v)
    n = len(v)
    k = n // 4
    mid = v[k:n - k] if n - 2 * k > 0 else v
    return sum(mid) / len(mid)


def iqm_ci(v, reps=10000, seed=23):
    rng = random.Random(seed)
    stats = sorted(iqm([rng.choice(v) for _ in v]) for _ in range(reps))
    return stats[int(0.025 * reps)], stats[int(0.975 * reps) - 1]


def table(rows, cols, worst_is_max=()):
    out = ["| seed | " + " | ".join(c for c, _ in cols) + " |", "|---|" + "---:|" * len(cols)]
    vals = {c: [] for c, _ in cols}
    for seed, j in rows:
        cells = []
        for c, f in cols:
            x = f(j)
            vals[c].append(x)
            cells.append(f"{x:.3f}" if isinstance(x, float) else str(x))
        out.append(f"| {seed} | " + " | ".join(cells) + " |")
    w = [max(vals[c]) if c in worst_is_max else min(vals[c]) for c, _ in cols]
    out.append("| **worst** | " + " | ".join(f"**{x:.3f}**" for x in w) + " |")
    out.append("| mean | " + " | ".join(f"{sum(vals[c]) / len(vals[c]):.3f}" for c, _ in cols) + " |")
    ci = [iqm_ci(vals[c]) for c, _ in cols]
    out.append("| IQM [95 % CI] | " + " | ".join(
        f"{iqm(vals[c]):.3f} [{lo:.3f}, {hi:.3f}]" for (c, _), (lo, hi) in zip(cols, ci)) + " |")
    return "\n".join(out), vals


def load(d):
    rows = []
    for f in sorted(glob.glob(os.path.join(d, "*", "summary.json"))):
        j = json.load(open(f))
        if "suite" in j or "completion_rate" in j:
            rows.append((os.path.basename(os.path.dirname(f)).replace("seed=", ""), j))
    return rows


def main():
    d = sys.argv[1]
    rows = load(d)
    if any("suite" in j for _, j in rows):  # a run still grading its suite is not done
        rows = [(s, j) for s, j in rows if "suite" in j]
    print(f"{len(rows)} seeds: {', '.join(s for s, _ in rows)}\n")
    cols = [("completion (200)", lambda j: j["completion_rate"]),
            ("rms mm", lambda j: j["tracking_rms_mm"]),
            ("max mm", lambda j: j["tracking_max_mm"])]
    if rows and "suite" in rows[0][1]:
        cols += [(c, (lambda c: lambda j: j["suite"][c]["completion_rate"])(c)) for c in CONDS]
        cols += [("worst cond.", lambda j: min(j["suite"][c]["completion_rate"] for c in CONDS))]
    t, vals = table(rows, cols, worst_is_max=("rms mm", "max mm"))
    print("Best policy (policy.ckpt): the 200-cycle evaluation and the test suite's completion per condition\n")
    print(t)
    if rows and "suite_last" in rows[0][1]:
        cols = [(c, (lambda c: lambda j: j["suite_last"][c]["completion_rate"])(c)) for c in CONDS]
        cols += [("worst cond.", lambda j: min(j["suite_last"][c]["completion_rate"] for c in CONDS))]
        t, _ = table(rows, cols)
        print("\nLast policy (last.ckpt): the test suite's completion per condition\n")
        print(t)
        cols = [(c, (lambda c: lambda j: j["suite"][c]["tracking_rms_mm"])(c)) for c in CONDS]
        t, _ = table(rows, cols, worst_is_max=tuple(CONDS))
        print("\nBest policy: the test suite's tracking rms per condition, mm\n")
        print(t)
    if rows:
        gap = [max(0.0, 0.95 - x) for x in vals["completion (200)"]]
        print(f"\nOptimality gap to 0.95 of the 200-cycle completion (mean over seeds): {sum(gap) / len(gap):.3f}")




def gaits(d):
    """The gaits sweep (runs/report/report_gaits): per seed, completion and rms of each gait."""
    runs = {}
    for f in glob.glob(os.path.join(d, "*", "summary.json")):
        name = os.path.basename(os.path.dirname(f))
        kv = dict(p.split("=") for p in name.split(","))
        runs.setdefault(kv["seed"], {})[kv["gait.type"]] = json.load(open(f))
    gts = ["ellipse", "cycloid", "points"]
    rows = [(s, g) for s, g in sorted(runs.items()) if all(t in g for t in gts)]
    cols = []
    for t in gts:
        cols.append((f"{t} completion", (lambda t: lambda g: g[t]["completion_rate"])(t)))
        cols.append((f"{t} rms mm", (lambda t: lambda g: g[t]["tracking_rms_mm"])(t)))
    print(f"{len(rows)} seeds: {', '.join(s for s, _ in rows)}\n")
    t, _ = table(rows, cols, worst_is_max=tuple(f"{t} rms mm" for t in gts))
    print(t)


if __name__ == "__main__":
    gaits(sys.argv[2]) if sys.argv[1] == "--gaits" else main()
