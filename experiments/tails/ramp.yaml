# Tuning bench of issue 23 (tuning seeds 1-3 only): the fig4 ramp task (15 mm stance clearance, a ramp in half
# the cycles, 600 attempts), graded for its tails: 200 chained evaluation cycles with a ramp drawn per cycle, and
# the test suite at 100 cycles per condition in independent chains of 20. Variants of the learner and the
# training are given with --set and --out (docs/tails-notebook.md lists every run).
# gaitlab run experiments/tails/ramp.yaml --jobs 2 --out runs/tails/<variant> --set KEY=VALUE ...
extends: ../paper/base.yaml
name: ramp
description: issue 23 tuning bench, ramp task, tails graded
gait:
  stance_clearance_m: 0.015
train:
  max_attempts: 600
ramp:
  enabled: true
  appear_probability: 0.5
  per_cycle: true
eval:
  cycles: 200
  run_suite: true
  suite_cycles: 100
  suite_chain_cycles: 20
output:
  figures: false
sweep:
  seed: [1, 2, 3]  # tuning seeds
compare:
  metrics: [completion_rate, tracking_rms_mm, tracking_max_mm, suite.nominal.completion_rate,
    suite.heavier.completion_rate, suite.lighter.completion_rate, suite.latency.completion_rate,
    suite.noise.completion_rate, suite.ramp.completion_rate, train_wall_s]
