# The flat cycloid with the paper's full budget: up to 3,600 attempts (gait cycles).
# Accuracy settings as in experiments/quickstart.yaml (see experiments/study_accuracy.yaml).
name: cycloid
description: flat cycloid, 3 kg load, the paper's budget of 3,600 attempts
seed: 1
load:
  mass_kg: 3
train:
  max_attempts: 3600
  eval_every_attempts: 50
  eval_cycles: 10   # keep the best policy by 10 greedy cycles, not 3: the 3-cycle winner often fails to hold
dqn:
  epsilon_decay_steps: 20000
actions:
  levels_rad_s: [-0.3, 0, 0.3]
reward:
  path: 0.3
task:
  reach_threshold_m: 0.002
state:
  include_velocities: true
eval:
  cycles: 20
