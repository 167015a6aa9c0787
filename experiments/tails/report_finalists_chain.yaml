# Issue 23's report, third session (report seeds 101-110; chosen on seeds 1-3, finalists_chain.yaml and
# payload_chain.yaml): report_finalists.yaml, whose finalists' grade also runs 200 chained ramp cycles first
# (train.finalist_chain_cycles). Training is report_finalists.yaml's, so its runs are graded again:
#   copy runs/report2/report_finalists/seed=N to runs/tails3/report_finalists_chain/seed=N, then
#   nice -n 10 gaitlab run experiments/tails/report_finalists_chain.yaml --jobs 2 --out runs/tails3 --resume
# (without the copies the same command trains from scratch to the same result). docs/RESULTS.md, Issue 23.
extends: report_finalists.yaml
name: report_finalists_chain
description: issue 23 report, session 3, E4 learner + finalists graded with 200 chained ramp cycles, report seeds
train:
  finalist_chain_cycles: 200
