# Resolved experiment: every key with the value this run used.
name: "quickstart"
description: "flat cycloid, 3 kg load, short training budget, tuned for tracking accuracy"
seed: 1
controller: dqn
policy_from: ""
train:
  max_attempts: 300
  max_steps: 2000000
  max_wall_s: 0
  converge_window: 20
  stop_when_solved: false
  eval_every_attempts: 25
  eval_cycles: 10
  checkpoint_every_attempts: 100
  checkpoint_replay: true
eval:
  cycles: 10
  seed_offset: 1000
  home_spread_deg: 2
  suite_cycles: 10
  run_suite: false
output:
  figures: true
  eval_log_cycles: 3
render:
  video: true
  video_every_n_steps: 4
  learning_window: 20
  format: [png, svg, pdf]
  width_mm: 85
  dpi: 300
  panel_height_mm: 40
  font_size_pt: 7
  label_font_size_pt: 7.5
  title_font_size_pt: 8
  line_width_pt: 0.9
  thin_line_pt: 0.45
  marker_radius_pt: 1.3
  padding_pt: 3
  tick_length_pt: 2.5
  target_ticks: 5
  posture_alpha: 0.5
  postures_per_cycle: 8
  video_width_px: 960
  video_height_px: 540
limb:
  link_length_m: [0.2, 0.2, 0.08]
  link_mass_kg: [0.6, 0.4, 0.2]
  hip_height_m: 0.4
  joint_lower_deg: [-90, -165, -120]
  joint_upper_deg: [120, 5, 120]
  velocity_limit_rad_s: 5
load:
  mass_kg: 3
  mode: fused
  model_mass_kg: .nan
terrain:
  gravity_m_s2: 9.81
  ramp_base_m: 0.1
  ramp_height_m: 0.03
  ramp_run_m: 0.03
sim:
  control_period_s: 0.01
  substeps: 10
  velocity_iterations: 10
  position_iterations: 3
  settle_steps: 10
  link_radius_m: 0.004
  terrain_skin_m: 0.002
  friction: 0.6
  limit_tolerance_deg: 0.5
  reset_rebuilds_world: true
motor:
  name: AK80-9
  direction: [1, 1, 1]
  gear_ratio: [1, 1, 1]
  zero_offset_rad: [0, 0, 0]
  kp_nm_per_rad: [10, 20, 60]
  kd_nm_s_per_rad: [5, 5, 4]
  bias_feedforward: true
  windup_limit_factor: 1
  torque_limit_nm: 18
  torque_scale: 1
  latency_s: 0.002
  armature_kg_m2: [0.00492, 0.00492, 0.00492]
  coulomb_friction_nm: [0.27, 0.27, 0.27]
  viscous_friction_nm_s_per_rad: [0.02, 0.02, 0.02]
  friction_smoothing_rad_s: 0.02
  quantize: true
  p_min_rad: -12.5
  p_max_rad: 12.5
  v_min_rad_s: -50
  v_max_rad_s: 50
  kp_min: 0
  kp_max: 500
  kd_min: 0
  kd_max: 5
  t_min_nm: -18
  t_max_nm: 18
sensor:
  angle_noise_rad: 0
  velocity_noise_rad_s: 0
randomize:
  payload_scale: [1, 1]
  model_payload_scale: [1, 1]
  link_mass_scale: [1, 1]
  friction_scale: [1, 1]
  torque_scale: [1, 1]
  latency_s: [0, 0]
  angle_noise_rad: [0, 0]
  velocity_noise_rad_s: [0, 0]
gait:
  type: cycloid
  stride_m: 0.16
  step_height_m: 0.04
  stance_clearance_m: 0.01
  center_x_m: 0
  points_per_cycle: 40
  swing_fraction: 0.5
  spacing: arc_length
  points_file: ""
ramp:
  enabled: false
  appear_probability: 0.5
  x_margin_m: 0
  swing_margin_m: 0.02
reward:
  reach: 10
  progress: 1
  progress_mode: binary
  progress_scale_m: 0.001
  step: -0.1
  fail: -50
  torque_balance: 0
  torque_mode: penalty
  torque_scale_nm: 1
  path: 0.3
  path_scale_m: 0.001
actions:
  levels_rad_s: [-0.3, 0, 0.3]
state:
  include_velocities: true
  include_previous_action: false
  angle_encoding: angle
  distance_scale_m: 0.02
  velocity_scale_rad_s: 0.5
task:
  reach_threshold_m: 0.002
  fail_distance_m: 0.03
  max_steps_per_point: 100
  home_hint_deg: [30, -60, 30]
  home_spread_deg: 0
  completion_is_terminal: false
ik:
  kp_per_s: 20
  damping_m: 0.01
  max_speed_rad_s: 0.5
  mode: points
  path_speed_m_s: 0.05
  max_lead_m: 0.01
  null_space_gain: 0
  posture_weight_nm_per_rad2: 0.3
  min_joint_height_m: 0.04
  barrier_weight_nm_per_m2: 10000
  quantize: false
dqn:
  hidden: [64, 64]
  lr: 0.001
  adam_beta1: 0.9
  adam_beta2: 0.999
  adam_epsilon: 1e-08
  max_grad_norm: 10
  gamma: 0.97
  huber_delta: 1
  double_dqn: true
  replay_capacity: 100000
  batch_size: 64
  learning_starts: 2000
  train_every: 1
  gradient_steps: 1
  target_update: polyak
  tau: 0.005
  target_sync_every: 1000
  epsilon_start: 1
  epsilon_end: 0.05
  epsilon_decay_steps: 20000
  epsilon_decay: linear
real:
  can_id: [1, 2, 3]
  master_can_id: 0
  soft_lower_deg: [-85, -160, -115]
  soft_upper_deg: [115, 0, 115]
  velocity_limit_rad_s: 5
  poll_lead_s: 0.0015
  stale_periods: 3
  startup_timeout_s: 0.5
  homing_speed_rad_s: 0.5
  homing_gain_1_s: 4
  homing_tolerance_deg: 0.5
  homing_timeout_s: 20
  stop_hold_s: 0.01
  reply_speed_margin_rad_s: 5
  reply_jump_margin_rad: 0.02
  soft_limit_tolerance_deg: 3
  temperature_warn_c: 65
  temperature_limit_c: 80
emulator:
  limp_timeout_s: 0.025
  long_replies: true
  temperature_c: 30
  drop_probability: 0
  delay_ms: 0
  garble_probability: 0
  silent_after_s: 0
  silent_joint: 0
  fault_after_s: 0
  fault_joint: 0
  fault_error_code: 0
  fault_heating_c_per_s: 0
  fault_drift_rad_s: 0
