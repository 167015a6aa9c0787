# Tuning bench of issue 23 (tuning seeds 1-3 only): the ramp bench's policies (experiments/tails/ramp.yaml,
# run into runs/tails/<variant>) on other gaits without retraining, 100 chained cycles each, ramps per cycle.
# gaitlab run experiments/tails/gaits.yaml --jobs 2 --out runs/tails/<variant> --set policy_from=runs/tails/<variant>/ramp/seed={seed}
extends: ../paper/base.yaml
name: gaits
description: issue 23 tuning bench, the ramp policies on other gaits
policy_from: runs/tails/base/ramp/seed={seed}
gait:
  stride_m: 0.2
  step_height_m: 0.05
  stance_clearance_m: 0.015
  points_file: experiments/paper/gaits/trapezoid.csv
ramp:
  enabled: true
  appear_probability: 0.5
  per_cycle: true
eval:
  cycles: 100
output:
  figures: false
sweep:
  gait.type: [ellipse, cycloid, points]
  seed: [1, 2, 3]  # tuning seeds
compare:
  metrics: [completion_rate, tracking_rms_mm, tracking_max_mm]
  by: [gait.type]
