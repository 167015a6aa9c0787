# The torque term's weight and schedule (issue 23's item 6) on tuning seeds 1-3, pruned by the median rule.
#   gaitlab tune experiments/tune/torque_7kg.yaml --space experiments/tune/torque.yaml --trials 20
# The objective is the trainer's validation score (completion, then rms), which does not see the torque
# difference itself: this space chooses the weight and schedule that cost tracking least. Compare the best
# trial's torque_diff_nm on the report seeds with the hand-chosen weight 2's before adopting it.
description: torque term weight and schedule at 7 kg, tuning seeds 1-3
seeds: [1, 2, 3]
sampler: tpe
startup_trials: 6
pruner: median
pruner_min_evaluations: 4
params:
  reward.torque_balance: {uniform: [0.5, 4.0]}
  train.torque_start: {categorical: [always, accurate]}
  train.torque_ramp_attempts: {int: [0, 200]}
