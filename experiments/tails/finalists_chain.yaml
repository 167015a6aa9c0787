# Issue 23, third session (tuning seeds 1-3 only): finalists.yaml, whose second grade also runs a long chain
# first: 200 chained cycles of the ramp task (ramps drawn per cycle, re-posed only after a failure, as the final
# evaluation), so that a finalist which loses cycles far down a chain is not chosen. Training is finalists.yaml's
# (train.finalist_chain_cycles acts after training), so its runs can be graded again instead of trained again:
#   nice -n 10 gaitlab run experiments/tails/finalists_chain.yaml --jobs 2 --out runs/tails3            # from scratch
#   or: copy runs/tails2/e4f/finalists/seed=N to runs/tails3/finalists_chain/seed=N, then the same command with
#   --resume (a finished run resumed with this key is graded again). docs/RESULTS.md, Issue 23, session 3.
extends: finalists.yaml
name: finalists_chain
description: issue 23 tuning bench, E4 learner, finalists graded again with 200 chained ramp cycles
train:
  finalist_chain_cycles: 200
