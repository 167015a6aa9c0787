# The experiment experiments/tune/smoke.yaml tunes: the quick start on a budget of seconds (12 attempts,
# a greedy evaluation every 4), for gaitlab tune's tests. Nothing learnt here means anything.
extends: ../quickstart.yaml
name: tune_tiny
train:
  max_attempts: 12
  eval_every_attempts: 4
  eval_cycles: 2
  checkpoint_every_attempts: 12
  checkpoint_replay: false
dqn:
  learning_starts: 200
  epsilon_decay_steps: 2000
  replay_capacity: 5000
eval:
  cycles: 2
output:
  figures: false
render:
  video: false
