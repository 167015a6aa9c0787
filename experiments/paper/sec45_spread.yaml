# Section 4.5 again, for the policies trained on a spread of gaits (run gait_spread.yaml first): every
# evaluation gait lies outside the training spread (a 20 × 5 cm half ellipse and cycloid, and the
# trapezoidal points gait), with random ramps, 20 cycles per seed.
# gaitlab run experiments/paper/gait_spread.yaml && gaitlab run experiments/paper/sec45_spread.yaml
extends: sec45_other_gaits.yaml
name: sec45_spread
description: spread-trained policies on gaits outside the spread, no retraining, random ramps
policy_from: runs/gait_spread/seed={seed}
