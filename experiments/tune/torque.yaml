# The torque term's weight and schedule (issue 23's item 6) on tuning seeds 1-3, pruned by the median rule.
#   gaitlab tune experiments/tune/torque_7kg.yaml --space experiments/tune/torque.yaml --trials 20
# The objective is the worst tuning seed's validation torque-difference reduction against the same seed
# trained without the term (reward.torque_balance 0, trained once per study), counted only when the kept
# policy completes every validation cycle (min_completion 1): the weight and schedule that balance the
# torques most without losing a cycle (docs/tuning.md, "The objective").
description: torque term weight and schedule at 7 kg, tuning seeds 1-3
seeds: [1, 2, 3]
objective: torque_balance
min_completion: 1.0
sampler: tpe
startup_trials: 6
pruner: median
pruner_min_evaluations: 4
params:
  reward.torque_balance: {uniform: [0.5, 4.0]}
  train.torque_start: {categorical: [always, accurate]}
  train.torque_ramp_attempts: {int: [0, 200]}
