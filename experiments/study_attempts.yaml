# Accuracy against training: the quick start's settings trained for 300, 600, 1,200 and 3,600 attempts
# (the paper's 3,600 gait cycles), 5 report seeds each; the greedy evaluation's rms and completion of the
# best policy against the budget answer "does more training help". Attempts to converge are reported
# both as the streak (train.converge_window completed attempts in a row) and as
# first_accurate_attempt: the first greedy evaluation that completes every cycle within 1.5 mm rms.
# gaitlab run experiments/study_attempts.yaml
extends: quickstart.yaml
name: study_attempts
description: quick start trained for 300 / 600 / 1200 / 3600 attempts, 5 report seeds
render:
  video: false
sweep:
  train.max_attempts: [300, 600, 1200, 3600]
  seed: [101, 102, 103, 104, 105]  # report seeds (docs/RESULTS.md): nothing was tuned on them
compare:
  metrics: [completion_rate, tracking_rms_mm, tracking_max_mm, cycles_to_converge, first_accurate_attempt, train_wall_s]
  by: [train.max_attempts]
