# Issue 23, third session (tuning seeds 1-3 only): payload.yaml (the misjudged-payload curriculum, whose
# screening chose wrongly on all three seeds), graded as finalists_chain.yaml: the finalists' grade runs 200
# chained ramp cycles first. Training is payload.yaml's, so its runs are graded again rather than trained again:
#   copy runs/tails2/payload/payload/seed=N to runs/tails3/payload_chain/seed=N, then
#   nice -n 10 gaitlab run experiments/tails/payload_chain.yaml --jobs 2 --out runs/tails3 --resume
# (without the copies the same command trains from scratch to the same result). docs/RESULTS.md, Issue 23.
extends: payload.yaml
name: payload_chain
description: issue 23 tuning bench, payload curriculum, finalists graded again with 200 chained ramp cycles
train:
  finalist_chain_cycles: 200
