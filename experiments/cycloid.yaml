# The flat cycloid with the paper's full budget: up to 3,600 attempts (gait cycles).
name: cycloid
description: flat cycloid, 3 kg load, the paper's budget of 3,600 attempts
seed: 1
load:
  mass_kg: 3
train:
  max_attempts: 3600
  eval_every_attempts: 50
eval:
  cycles: 20
