# The paper's set-up shared by the experiments of experiments/paper/ (each extends this file):
# the flat cycloid of DESIGN §3, a 3 kg load, the five reward terms, and a training budget that stops
# once the policy is solved (converged, and a greedy evaluation completed every cycle).
extends: ../quickstart.yaml
description: the paper's set-up
load:
  mass_kg: 3
train:
  max_attempts: 600
  eval_every_attempts: 25
  stop_when_solved: true
eval:
  cycles: 10
render:
  video: false
