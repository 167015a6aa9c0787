# Issue 23, third session (tuning seeds 1-3 only): gaits.yaml with the policies the finalists chose
# (finalists_chain.yaml, run into runs/tails3: on seeds 1-3 the same policy.ckpt as finalists.yaml's, byte for byte)
# on the 20 x 5 cm ellipse and cycloid and the points gait without retraining, 100 chained cycles each.
# nice -n 10 gaitlab run experiments/tails/gaits_finalists.yaml --jobs 2 --out runs/tails3
extends: gaits.yaml
name: gaits_finalists
description: issue 23 tuning bench, the finalists' ramp policies on other gaits
policy_from: runs/tails3/finalists_chain/seed={seed}
dqn:  # as finalists.yaml (the policy's learner; evaluation does not use these)
  n_step: 3
  lr_schedule: cosine
  lr_end: 0.0001
  lr_decay_steps: 120000
  average_tau: 0.005
