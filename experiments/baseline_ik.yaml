# The classical baseline: damped-least-squares resolved-rate IK on the same limb, gait, loads and metrics,
# with null-space torque balancing off and on. Nothing is trained; each run evaluates at once. The target moves
# along the gait at 5 cm/s (about 7 s per cycle) with its velocity as feed-forward.
# gaitlab run experiments/baseline_ik.yaml   → runs/baseline_ik/table.md
name: baseline_ik
description: DLS IK, loads 3/4/7 kg, null-space torque balancing off and on
controller: ik
load:
  mass_kg: 3
ik:
  mode: track
  path_speed_m_s: 0.05
  kp_per_s: 20
eval:
  cycles: 10
render:
  video: false
sweep:
  load.mass_kg: [3, 4, 7]
  ik.null_space_gain: [0, 0.2]
compare:
  metrics: [tracking_rms_mm, tracking_max_mm, completion_rate, torque_diff_nm, cycle_time_s]
  by: [load.mass_kg]
  against: ik.null_space_gain
