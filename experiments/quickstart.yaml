# Quick start: the flat cycloid, 3 kg at the endpoint, a budget that trains in about a minute on 2 cores.
name: quickstart
description: flat cycloid, 3 kg load, short training budget
seed: 1
load:
  mass_kg: 3
train:
  max_attempts: 400
  eval_every_attempts: 25
  stop_when_solved: true
dqn:
  epsilon_decay_steps: 20000
eval:
  cycles: 10
