# The classical baseline: damped-least-squares resolved-rate IK on the same limb, gait, loads and metrics,
# with null-space torque balancing off and on (gain 0.25, chosen on seeds 1-3: 0.2 left the 3 kg torque
# reduction under 25 % on seed 2). Nothing is trained; each run evaluates at once. The target moves
# along the gait at 5 cm/s (about 7 s per cycle) with its velocity as feed-forward. The IK commands the whole
# motor interface (issue 24): its joint reference, that reference's speed, and the model's inverse-dynamics torque
# with an integral on the joints' lag as τ_ff (docs/design.md §4); `--set ik.command=velocity` sends only the
# speed, through the host's velocity law, as the DQN does.
# gaitlab run experiments/baseline_ik.yaml   → runs/baseline_ik/table.md
name: baseline_ik
description: DLS IK, loads 3/4/7 kg, null-space torque balancing off and on
controller: ik
load:
  mass_kg: 3
ik:
  command: impedance
  mode: track
  path_speed_m_s: 0.05
  kp_per_s: 20
eval:
  cycles: 10
render:
  video: false
sweep:
  load.mass_kg: [3, 4, 7]
  ik.null_space_gain: [0, 0.25]
compare:
  metrics: [tracking_rms_mm, tracking_max_mm, completion_rate, torque_diff_nm, cycle_time_s]
  by: [load.mass_kg]
  against: ik.null_space_gain
