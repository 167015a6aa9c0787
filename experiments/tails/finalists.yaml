# Issue 23, second session (tuning seeds 1-3 only): the ramp bench (ramp.yaml) with the E4 learner chosen
# last session, and the winner's curse answered: the screening (10 nominal validation cycles every 25
# attempts) keeps its 4 best policies, and after training each is graded again on every validation-suite
# condition in 20 independent chains of 5 cycles (100 cycles a condition, on seeds of their own); the best
# of that grade is the policy. finalists.csv in each run lists both grades, so the screening's own choice
# (rank 1) can be evaluated beside it (examples/tails/screen_best.sh). docs/tails-notebook.md, S1.
# nice -n 10 gaitlab run experiments/tails/finalists.yaml --jobs 1 --out runs/tails2/e4
extends: ramp.yaml
name: finalists
description: issue 23 tuning bench, E4 learner, screening finalists graded again
dqn:  # the E4 learner (docs/RESULTS.md, Issue 23)
  n_step: 3
  lr_schedule: cosine
  lr_end: 0.0001
  lr_decay_steps: 120000
  average_tau: 0.005
train:
  finalists: 4
  finalist_chains: 20
