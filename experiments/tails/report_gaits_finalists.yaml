# Issue 23's report, third session (report seeds 101-110): report_gaits.yaml with the policies the finalists chose
# (report_finalists_chain.yaml, run into runs/tails3) on the 20 x 5 cm ellipse and cycloid and the points gait
# without retraining, 100 chained cycles each, a ramp drawn per cycle.
# nice -n 10 gaitlab run experiments/tails/report_gaits_finalists.yaml --jobs 2 --out runs/tails3
extends: report_gaits.yaml
name: report_gaits_finalists
description: issue 23 report, session 3, the finalists' ramp policies on other gaits, report seeds
policy_from: runs/tails3/report_finalists_chain/seed={seed}
