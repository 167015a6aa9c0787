# Figure 3: the flat cycloid, 5 report seeds. Each seed's folder holds trajectory.png (W and G frames) and
# torque.png; the top folder the table over seeds.
# gaitlab run experiments/paper/fig3_cycloid.yaml
extends: base.yaml
name: fig3_cycloid
description: flat cycloid, 3 kg, 5 report seeds
sweep:
  seed: [101, 102, 103, 104, 105]  # report seeds (docs/RESULTS.md): nothing was tuned on them
compare:
  metrics: [cycles_to_converge, completion_rate, tracking_rms_mm, tracking_max_mm, torque_diff_nm, train_wall_s]
