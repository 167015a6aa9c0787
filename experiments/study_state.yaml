# The paper's 5-value state against the state with joint speeds, on cycloid.yaml's settings with a
# shorter budget (600 attempts) so the six runs fit in a few minutes on 2 cores (--jobs 2).
extends: cycloid.yaml
name: study_state
description: 5-value state vs state with joint speeds, cycloid settings, 600 attempts, 3 seeds
train:
  max_attempts: 600
sweep:
  state.include_velocities: [false, true]
  seed: [1, 2, 3]
compare:
  metrics: [cycles_to_converge, tracking_rms_mm, tracking_max_mm, completion_rate, train_wall_s, train_steps_per_s]
  by: [state.include_velocities]
  against: seed
