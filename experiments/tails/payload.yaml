# Issue 23, second session (tuning seeds 1-3 only): finalists.yaml trained on a misjudged payload, the hole
# the report seeds showed (suite "lighter" 0.00 on seed 105, "heavier" 0.02 on seed 108 with the E4 learner):
# each training chain's true payload is drawn in 0.7-1.3 times load.mass_kg while the controllers' model keeps
# 3 kg (the suite's heavier and lighter conditions are the ends), through a curriculum that starts on the
# nominal payload and widens the range by a quarter after each block of 20 attempts that completes 90 %.
# Variants (hard-plant replay, a misjudged model too) with --set; docs/tails-notebook.md, S2-.
# nice -n 10 gaitlab run experiments/tails/payload.yaml --jobs 1 --out runs/tails2/payload
extends: finalists.yaml
name: payload
description: issue 23 tuning bench, E4 learner + finalists, payload randomized through a curriculum
randomize:
  payload_scale: [0.7, 1.3]
train:
  randomize_width_start: 0
  randomize_width_step: 0.25
  randomize_widen_completion: 0.9
  randomize_widen_window: 20
