# Figure 3: the flat cycloid, 3 seeds. Each seed's folder holds trajectory.png (W and G frames) and
# torque.png; the top folder the table over seeds.
# gaitlab run experiments/paper/fig3_cycloid.yaml
extends: base.yaml
name: fig3_cycloid
description: flat cycloid, 3 kg, 3 seeds
sweep:
  seed: [1, 2, 3]
compare:
  metrics: [cycles_to_converge, completion_rate, tracking_rms_mm, tracking_max_mm, torque_diff_nm, train_wall_s]
