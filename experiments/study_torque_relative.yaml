# Tuning study (seeds 1-3, never reported as a result): the weight of the load-following torque term
# (reward.torque_mode: relative, −D / (mean |τ| + 1 N·m)) at the lightest and heaviest load. The weight
# chosen here is the one experiments/paper/table1_relative.yaml reports on seeds 101-105.
# gaitlab run experiments/study_torque_relative.yaml
extends: paper/base.yaml
name: study_torque_relative
description: torque term weight (relative mode) × load 3 / 7 kg, tuning seeds 1-3
render:
  video: false
reward:
  torque_mode: relative
sweep:
  load.mass_kg: [3, 7]
  reward.torque_balance: [0, 1, 2, 4]
  seed: [1, 2, 3]
compare:
  metrics: [torque_diff_nm, completion_rate, tracking_rms_mm]
  by: [load.mass_kg]
  against: reward.torque_balance
