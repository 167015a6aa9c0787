# Issue 23's report, second session (report seeds 101-110; everything was chosen on seeds 1-3, docs/tails-notebook.md
# S1): the ramp bench with the E4 learner (its training as in report_ramp.yaml), and the screening's 4 best policies
# graded again on 100 cycles per validation-suite condition. Graded as report_ramp.yaml.
# nice -n 10 gaitlab run experiments/tails/report_finalists.yaml --jobs 2 --out runs/report2
extends: finalists.yaml
name: report_finalists
description: issue 23 report, session 2, E4 learner + finalists, report seeds
sweep:
  seed: [101, 102, 103, 104, 105, 106, 107, 108, 109, 110]  # report seeds: nothing was tuned on them
