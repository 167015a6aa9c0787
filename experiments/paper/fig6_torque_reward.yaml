# Figures 5 and 6: without and with the torque-balance reward at 3 kg; 5 report seeds each. The top folder holds
# torque_comparison.png (the two configurations stacked on one time axis) and the table with the relative
# change of the torque difference (the paper's "optimisation rate").
# gaitlab run experiments/paper/fig6_torque_reward.yaml
extends: base.yaml
name: fig6_torque_reward
description: torque-balance reward off and on (penalty form), 3 kg, 5 report seeds
reward:
  torque_mode: penalty
sweep:
  reward.torque_balance: [0, 0.5]
  seed: [101, 102, 103, 104, 105]  # report seeds (docs/RESULTS.md): nothing was tuned on them
compare:
  metrics: [torque_diff_nm, completion_rate, tracking_rms_mm]
  by: [load.mass_kg]
  against: reward.torque_balance
