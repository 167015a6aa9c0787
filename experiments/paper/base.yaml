# The set-up shared by the experiments of experiments/paper/ (each extends this file): the flat cycloid of
# docs/design.md §4 with a 3 kg load, the paper's five reward terms plus the optional path term, and a fixed budget of
# 300 attempts (gait cycles) with a greedy evaluation every 25 keeping the best policy.
# Beyond the paper (chosen on tuning seeds 1-3 by experiments/study_accuracy.yaml and study_state.yaml, with
# the first version's actuator): ±0.3 rad/s action levels, a 2 mm reach threshold, the joint speeds in the
# state, a per-step cost on the distance to the gait path, and the best policy chosen on 10-cycle evaluations.
# These are the settings of experiments/quickstart.yaml; the papers' files report on seeds 101-105.
description: the paper's set-up
load:
  mass_kg: 3
actions:
  levels_rad_s: [-0.3, 0, 0.3]
state:
  include_velocities: true
reward:
  path: 0.3
task:
  reach_threshold_m: 0.002
dqn:
  epsilon_decay_steps: 20000
train:
  max_attempts: 300
  eval_every_attempts: 25
  eval_cycles: 10
eval:
  cycles: 10
render:
  video: false
