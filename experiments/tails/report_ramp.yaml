# Issue 23's report on the ramp (report seeds 101-110; the choices were made on seeds 1-3 with
# experiments/tails/ramp.yaml, notes in docs/RESULTS.md): the fig4 ramp task (15 mm stance clearance, a ramp
# in half the cycles, 600 attempts) with today's defaults, graded for its tails: 200 chained evaluation
# cycles with a ramp drawn per cycle, and the test suite at 100 cycles per condition in independent chains
# of 20, for the best and the last policy.
# gaitlab run experiments/tails/report_ramp.yaml --jobs 2
extends: ramp.yaml
name: report_ramp
description: issue 23 report, ramp task, tails graded, report seeds
dqn:  # the defaults chosen on seeds 1-3 (dqn.*'s docs), spelled out so older builds run the same
  n_step: 3
  lr_schedule: cosine
  lr_end: 0.0001
  lr_decay_steps: 120000
  average_tau: 0.005
sweep:
  seed: [101, 102, 103, 104, 105, 106, 107, 108, 109, 110]  # report seeds: nothing was tuned on them
