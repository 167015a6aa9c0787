# Section 4.5: the policies trained on the cycloid with random ramps (run fig4_ramp.yaml first) evaluated,
# without retraining, on other gaits with random ramps: a half-ellipse and a cycloid, both longer (20 cm) and
# taller (5 cm) than the training gait, and a user's `points` gait (a trapezoidal step, gaits/trapezoid.csv).
# gaitlab run experiments/paper/fig4_ramp.yaml && gaitlab run experiments/paper/sec45_other_gaits.yaml
extends: base.yaml
name: sec45_other_gaits
description: cycloid-trained policies on other gaits, no retraining, random ramps
policy_from: runs/fig4_ramp/seed={seed}
gait:
  stride_m: 0.2
  step_height_m: 0.05
  stance_clearance_m: 0.015
  points_file: experiments/paper/gaits/trapezoid.csv
ramp:
  enabled: true
  appear_probability: 0.5
eval:
  cycles: 20
sweep:
  gait.type: [ellipse, cycloid, points]
  seed: [101, 102, 103, 104, 105]  # report seeds (docs/RESULTS.md): nothing was tuned on them
compare:
  metrics: [completion_rate, tracking_rms_mm, tracking_max_mm]
  by: [gait.type]
