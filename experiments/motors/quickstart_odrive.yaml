# The quick start and report seeds on ODrive's drive law (motor.model: odrive_cascade, docs/design.md §3): the same
# actuator's mechanics (torque limit, rotor inertia, friction), but the drive runs its own cascaded position/velocity
# loop at 8 kHz on Set_Input_Pos (Input_Pos = the host's integrated reference, Vel_FF = the speed command, Torque_FF =
# the model's bias torque), and the host reads the cyclic Encoder_Estimates (every 10 ms, 5.5 ms old on average)
# instead of a reply to each command.
# gaitlab run experiments/motors/quickstart_odrive.yaml
extends: quickstart_ak80.yaml
name: quickstart_odrive
sweep:
  seed: [101, 102, 103, 104, 105, 106, 107, 108, 109, 110]  # report seeds: nothing was tuned on them
motor:
  name: ODrive (cascade) on the AK80-9's mechanics
  model: odrive_cascade
  # No poll before the command: the host sends Set_Input_Pos from the estimate it holds, three 8-byte frames at
  # 1 Mbit/s (~0.4 ms).
  latency_s: 0.0005
  # The firmware's gains (pos_gain 20 (turn/s)/turn, vel_gain 1/6 N·m/(turn/s), vel_integrator_gain 1/3, the
  # defaults) are a bare motor's: a velocity loop of 0.0265 N·m·s/rad on 0.5 kg·m² never completed a cycle
  # (completion 0.00 on tuning seeds 1-3). The cascade at the MIT law's stiffness: vel_gain = kd, pos_gain = kp/kd, so
  # vel_gain × pos_gain = kp (10, 20, 60 N·m/rad). No drive integrator: the host's integrated reference already
  # gives integral action on the speed, and a second one only lagged (seeds 1-3, rms mean (worst): integrator 0
  # 0.581 (0.767) mm, 2.5/2.5/2 N·m/rad 0.603 (0.775), the firmware's ratio to vel_gain, 10/10/8, 0.695 (0.808); all
  # three completion 1.00).
  odrive_pos_gain_rad_s_per_rad: [2, 4, 15]
  odrive_vel_gain_nm_s_per_rad: [5, 5, 4]
  odrive_vel_integrator_gain_nm_per_rad: [0, 0, 0]
  # The estimates at the firmware's 10 ms (motor.odrive_feedback_period_s default): every 2 ms (1.5 ms old on
  # average) tracked no better on seeds 1-3 (0.644 (0.821) mm against 0.581 (0.767)).
  # CANSimple carries IEEE floats: nothing to quantise (the MIT codec's 12/16-bit fields are not this drive's).
  quantize: false
