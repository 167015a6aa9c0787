#!/usr/bin/env python3
"""summarize.py DIR...: per-seed tails of tuning runs (DIR = a sweep folder such as runs/tails/base/ramp).
For each folder: per seed, completion / rms / max of the final evaluation, each suite condition's completion
(best policy, and last), and the worst seed of each column."""
import json, os, sys, glob

def load(d):
    rows = {}
    for f in sorted(glob.glob(os.path.join(d, "*", "summary.json"))):
        j = json.load(open(f))
        rows[os.path.basename(os.path.dirname(f))] = j
    return rows

for d in sys.argv[1:]:
    rows = load(d)
    if not rows:
        print(d, ": nothing"); continue
    conds = []
    for j in rows.values():
        for c in j.get("suite", {}):
            if c not in conds: conds.append(c)
    head = ["run", "compl", "rms", "max", "att"] + [c[:7] for c in conds] + ["worstS", "lastW", "wall"]
    print(d)
    print(" ".join(f"{h:>8}" for h in head))
    cols = {h: [] for h in head[1:]}
    for name, j in rows.items():
        vals = [j["completion_rate"], j["tracking_rms_mm"], j["tracking_max_mm"], j.get("train_cycles", 0)]
        suite = [j["suite"][c]["completion_rate"] for c in conds] if "suite" in j else []
        worst = min(suite) if suite else float("nan")
        last = [j["suite_last"][c]["completion_rate"] for c in conds] if "suite_last" in j else []
        lastw = min(last) if last else float("nan")
        vals += suite + [worst, lastw, j.get("train_wall_s", 0)]
        for h, v in zip(head[1:], vals): cols[h].append(v)
        print(f"{name:>8} " + " ".join(f"{v:8.3f}" for v in vals))
    def worst(h, v):
        return max(v) if h in ("rms", "max") else min(v)
    print(f"{'worst':>8} " + " ".join(f"{worst(h, v):8.3f}" for h, v in cols.items()))
    print(f"{'mean':>8} " + " ".join(f"{sum(v)/len(v):8.3f}" for v in cols.values()))
