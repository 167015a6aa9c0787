#!/usr/bin/env python3
"""paired.py NEW_SWEEP OLD_SWEEP: issue 23 session 2, the finalists against the screening on the report seeds. NEW_SWEEP
trained with train.finalists (runs/report2/report_finalists), OLD_SWEEP the same training without them
(runs/report/report_ramp: rank 1 of finalists.csv is its policy.ckpt byte for byte). Per seed whose suite is done: the
rank chosen, both grades, the 200-cycle completion and the worst test-suite condition of each choice."""
import json, csv, os, sys
C = ["nominal", "heavier", "lighter", "latency", "noise", "ramp"]
new_d, old_d = sys.argv[1], sys.argv[2]
rows = []
for s in range(101, 111):
    n = os.path.join(new_d, f"seed={s}"); o = os.path.join(old_d, f"seed={s}")
    if not os.path.exists(os.path.join(n, "suite.csv")): continue
    jn = json.load(open(os.path.join(n, "summary.json"))); jo = json.load(open(os.path.join(o, "summary.json")))
    f = list(csv.DictReader(open(os.path.join(n, "finalists.csv"))))
    ch = next(r for r in f if r["chosen"] == "1")
    wn = min(jn["suite"][c]["completion_rate"] for c in C); wo = min(jo["suite"][c]["completion_rate"] for c in C)
    cn = min(C, key=lambda c: jn["suite"][c]["completion_rate"])
    rows.append((s, ch["rank"], float(f[0]["grade_completion"]), float(ch["grade_completion"]),
                 jo["completion_rate"], jn["completion_rate"], jn["tracking_rms_mm"], jn["tracking_max_mm"], wo, wn, cn))
print("| seed | rank chosen | grade rank 1 → chosen | 200-cycle completion, last session → finalists | rms mm | max mm | worst suite condition, last session → finalists |")
print("|---|---|---|---|---:|---:|---|")
for r in rows:
    print(f"| {r[0]} | {r[1]} of 4 | {r[2]:.2f} → {r[3]:.2f} | {r[4]:.3f} → **{r[5]:.3f}** | {r[6]:.2f} | {r[7]:.1f} | {r[8]:.2f} → **{r[9]:.2f}** ({r[10]}) |")
if rows:
    k = len(rows)
    print(f"| **worst** | | | {min(r[4] for r in rows):.3f} → **{min(r[5] for r in rows):.3f}** | {max(r[6] for r in rows):.2f} | {max(r[7] for r in rows):.1f} | {min(r[8] for r in rows):.2f} → **{min(r[9] for r in rows):.2f}** |")
    print(f"| mean | | | {sum(r[4] for r in rows)/k:.3f} → {sum(r[5] for r in rows)/k:.3f} | {sum(r[6] for r in rows)/k:.2f} | {sum(r[7] for r in rows)/k:.1f} | {sum(r[8] for r in rows)/k:.3f} → {sum(r[9] for r in rows)/k:.3f} |")
