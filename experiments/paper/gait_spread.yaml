# Gaits that generalise: fig4_ramp's training (cycloid, random ramps) with each attempt's stride and
# step height drawn from 12-17.6 cm × 3-4.4 cm (0.75-1.1 × the 16 × 4 cm cycloid), and twice the
# budget. experiments/paper/sec45_spread.yaml then evaluates these policies, without retraining, on
# gaits outside that spread. The spread and budget were chosen before any report seed was run.
# gaitlab run experiments/paper/gait_spread.yaml && gaitlab run experiments/paper/sec45_spread.yaml
extends: fig4_ramp.yaml
name: gait_spread
description: fig4_ramp trained on a spread of cycloids (stride 12-17.6 cm, step 3-4.4 cm), 1200 attempts
train:
  max_attempts: 1200
  gait_stride_scale: [0.75, 1.1]
  gait_step_height_scale: [0.75, 1.1]
