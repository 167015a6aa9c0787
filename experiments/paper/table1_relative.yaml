# Table 1 with the load-following torque term (reward.torque_mode: relative, −D / (mean |τ| + 1 N·m)):
# loads of 3, 4 and 7 kg × the term off and on, on the report seeds. The weight comes from
# experiments/study_torque_relative.yaml (tuning seeds 1-3): 2, the smallest weight that gave 10 % at 7 kg.
# gaitlab run experiments/paper/table1_relative.yaml
extends: table1_loads.yaml
name: table1_relative
description: loads 3, 4, 7 kg × relative torque term off/on, 5 report seeds
reward:
  torque_mode: relative
sweep:
  load.mass_kg: [3, 4, 7]
  reward.torque_balance: [0, 2]
  seed: [101, 102, 103, 104, 105]  # report seeds (docs/RESULTS.md): nothing was tuned on them
