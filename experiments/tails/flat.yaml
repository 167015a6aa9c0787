# Tuning bench of issue 23 (tuning seeds 1-3 only): the quick start (flat cycloid, 300 attempts) graded over
# 200 chained cycles.
# gaitlab run experiments/tails/flat.yaml --jobs 2 --out runs/tails/<variant> --set KEY=VALUE ...
extends: ../quickstart.yaml
name: flat
description: issue 23 tuning bench, the quick start over 200 cycles
eval:
  cycles: 200
output:
  figures: false
render:
  video: false
sweep:
  seed: [1, 2, 3]  # tuning seeds
compare:
  metrics: [completion_rate, tracking_rms_mm, tracking_max_mm, train_wall_s]
