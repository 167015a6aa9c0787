# Issue 23's report on the flat cycloid (report seeds 101-110): the quick start with today's defaults,
# graded over 200 chained cycles.
# gaitlab run experiments/tails/report_flat.yaml --jobs 2
extends: flat.yaml
name: report_flat
description: issue 23 report, the quick start over 200 cycles, report seeds
dqn:  # the defaults chosen on seeds 1-3 (dqn.*'s docs), spelled out so older builds run the same
  n_step: 3
  lr_schedule: cosine
  lr_end: 0.0001
  lr_decay_steps: 120000
  average_tau: 0.005
sweep:
  seed: [101, 102, 103, 104, 105, 106, 107, 108, 109, 110]  # report seeds: nothing was tuned on them
