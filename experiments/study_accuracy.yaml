# Tracking accuracy on the flat cycloid (3 kg): the old quick start's action levels and reward against the
# tuned ones, on quickstart.yaml's other settings (2 mm reach threshold, joint speeds in the state,
# 300 attempts). 12 runs; run with --jobs 2 --no-figures (about 4 minutes on 2 cores).
extends: quickstart.yaml
name: study_accuracy
description: action levels x path cost on the flat cycloid, 3 seeds
# Pinned to the 3-cycle selection these numbers were measured with; quickstart.yaml itself uses 10
# (same training, recommended cell: 0.77 -> 0.75 mm rms, 3.5 -> 2.85 mm max over seeds 1-3).
train:
  eval_cycles: 3
sweep:
  actions.levels_rad_s: [[-0.5, 0, 0.5], [-0.3, 0, 0.3]]
  reward.path: [0, 0.3]
  seed: [1, 2, 3]
compare:
  metrics: [cycles_to_converge, tracking_rms_mm, tracking_max_mm, completion_rate, train_wall_s, train_steps_per_s]
  by: [actions.levels_rad_s, reward.path]
  against: seed
