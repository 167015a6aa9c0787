# Issue 23's report on other gaits without retraining (report seeds 101-110): the policies of
# experiments/tails/report_ramp.yaml (run first, into runs/report) on the 20 x 5 cm ellipse and cycloid and
# the points gait, 100 chained cycles each, a ramp drawn per cycle.
# gaitlab run experiments/tails/report_gaits.yaml --jobs 2 --out runs/report
extends: gaits.yaml
name: report_gaits
description: issue 23 report, the ramp policies on other gaits, report seeds
policy_from: runs/report/report_ramp/seed={seed}
dqn:  # as report_ramp.yaml (the policy's learner; evaluation does not use these)
  n_step: 3
  lr_schedule: cosine
  lr_end: 0.0001
  lr_decay_steps: 120000
  average_tau: 0.005
sweep:
  gait.type: [ellipse, cycloid, points]
  seed: [101, 102, 103, 104, 105, 106, 107, 108, 109, 110]  # report seeds: nothing was tuned on them
