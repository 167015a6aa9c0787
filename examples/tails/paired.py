#!/usr/bin/env python3
"""paired.py NEW_SWEEP OLD_SWEEP: issue 23, two choices of policy on the same training, seed by seed.
Session 2: NEW_SWEEP trained with train.finalists (runs/report2/report_finalists), OLD_SWEEP the same training
without them (runs/report/report_ramp: rank 1 of finalists.csv is its policy.ckpt byte for byte). Session 3: NEW_SWEEP
the same runs graded again with train.finalist_chain_cycles (runs/tails3/...), OLD_SWEEP the runs it was copied from.
Per seed whose suite is done (every seed=N folder of NEW_SWEEP): the rank chosen (and OLD_SWEEP's, when it had
finalists), both grades, the long chain's completion of the chosen finalist (when graded with one), the 200-cycle
completion and the worst test-suite condition of each choice."""
import json, csv, os, sys
C = ["nominal", "heavier", "lighter", "latency", "noise", "ramp"]
new_d, old_d = sys.argv[1], sys.argv[2]
seeds = sorted(int(d[5:]) for d in os.listdir(new_d) if d.startswith("seed=") and d[5:].isdigit())


def chosen(run):
    path = os.path.join(run, "finalists.csv")
    if not os.path.exists(path): return None, None
    f = list(csv.DictReader(open(path)))
    return f, next(r for r in f if r["chosen"] == "1")


rows = []
for s in seeds:
    n = os.path.join(new_d, f"seed={s}"); o = os.path.join(old_d, f"seed={s}")
    if not os.path.exists(os.path.join(n, "suite.csv")): continue
    jn = json.load(open(os.path.join(n, "summary.json"))); jo = json.load(open(os.path.join(o, "summary.json")))
    if "suite" not in jn: continue  # a resumed run whose suite is under way
    f, ch = chosen(n)
    _, och = chosen(o)
    wn = min(jn["suite"][c]["completion_rate"] for c in C); wo = min(jo["suite"][c]["completion_rate"] for c in C)
    cn = min(C, key=lambda c: jn["suite"][c]["completion_rate"])
    chain = float(ch.get("chain_completion", "nan"))
    rows.append((s, f"{och['rank']} → {ch['rank']}" if och else ch["rank"], float(f[0]["grade_completion"]),
                 float(ch["grade_completion"]), chain, jo["completion_rate"], jn["completion_rate"],
                 jn["tracking_rms_mm"], jn["tracking_max_mm"], wo, wn, cn))
print("| seed | rank chosen (of 4) | grade rank 1 → chosen | chain, chosen | 200-cycle completion, old → new | rms mm | max mm | worst suite condition, old → new |")
print("|---|---|---|---:|---|---:|---:|---|")
for r in rows:
    print(f"| {r[0]} | {r[1]} | {r[2]:.2f} → {r[3]:.2f} | {r[4]:.3f} | {r[5]:.3f} → **{r[6]:.3f}** | {r[7]:.2f} | {r[8]:.1f} | {r[9]:.2f} → **{r[10]:.2f}** ({r[11]}) |")
if rows:
    k = len(rows)
    print(f"| **worst** | | | | {min(r[5] for r in rows):.3f} → **{min(r[6] for r in rows):.3f}** | {max(r[7] for r in rows):.2f} | {max(r[8] for r in rows):.1f} | {min(r[9] for r in rows):.2f} → **{min(r[10] for r in rows):.2f}** |")
    print(f"| mean | | | | {sum(r[5] for r in rows)/k:.3f} → {sum(r[6] for r in rows)/k:.3f} | {sum(r[7] for r in rows)/k:.2f} | {sum(r[8] for r in rows)/k:.1f} | {sum(r[9] for r in rows)/k:.3f} → {sum(r[10] for r in rows)/k:.3f} |")
