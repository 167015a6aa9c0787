# Quick start: the flat cycloid, 3 kg at the endpoint, a budget that trains in under a minute on 2 cores.
# Accuracy settings from experiments/study_accuracy.yaml: ±0.3 rad/s levels, a per-step path cost,
# a 2 mm reach threshold, the joint speeds in the state, and the best policy chosen by 10-cycle evaluations.
name: quickstart
description: flat cycloid, 3 kg load, short training budget, tuned for tracking accuracy
seed: 1
load:
  mass_kg: 3
train:
  max_attempts: 300
  eval_every_attempts: 25
  eval_cycles: 10   # keep the best policy by 10 greedy cycles, not 3: the 3-cycle winner often fails to hold
  stop_when_solved: false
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
  cycles: 10
