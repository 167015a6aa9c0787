# The stiff velocity servo of gaitlab's first version, kept for comparison only (extend it after an
# experiment: `extends: [../quickstart.yaml, motors/stiff_servo.yaml]`). Its gains are 12 times
# what an AK80-9 accepts, it has no rotor inertia, friction, quantisation or latency, and it
# saturates at 40 N·m; its protocol ranges are widened to carry those gains.
motor:
  name: stiff-servo
  kp_nm_per_rad: [600, 300, 60]
  kd_nm_s_per_rad: [60, 30, 6]
  torque_limit_nm: 40
  latency_s: 0
  armature_kg_m2: [0, 0, 0]
  coulomb_friction_nm: [0, 0, 0]
  viscous_friction_nm_s_per_rad: [0, 0, 0]
  quantize: false
  kp_max: 1000
  kd_max: 100
  t_min_nm: -40
  t_max_nm: 40
