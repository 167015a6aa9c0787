# Table 1: loads of 3, 4 and 7 kg × torque-balance reward off and on; 5 report seeds each (30 runs).
# gaitlab run experiments/paper/table1_loads.yaml   → runs/table1_loads/table.md, bars_torque_diff_nm.png
extends: base.yaml
name: table1_loads
description: loads 3, 4, 7 kg × torque-balance reward off/on, 5 report seeds
reward:
  torque_mode: penalty
sweep:
  load.mass_kg: [3, 4, 7]
  reward.torque_balance: [0, 0.5]
  seed: [101, 102, 103, 104, 105]  # report seeds (docs/RESULTS.md): nothing was tuned on them
compare:
  metrics: [torque_diff_nm, completion_rate, tracking_rms_mm]
  by: [load.mass_kg]
  against: reward.torque_balance
