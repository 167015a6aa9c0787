# A tiny space whose trials take seconds (gaitlab tune's tests): three keys of experiments/tune/tiny.yaml.
#   gaitlab tune experiments/tune/tiny.yaml --space experiments/tune/smoke.yaml --trials 4
description: smoke test of gaitlab tune, seconds per trial
seeds: [1, 2]
sampler: random
pruner: median
startup_trials: 2
pruner_min_evaluations: 1
report_seeds: [101, 102]
params:
  dqn.lr: {log_uniform: [1.0e-4, 3.0e-3]}
  reward.path: {uniform: [0.0, 0.6]}
  train.torque_start: {categorical: [always, accurate]}
