# Training that survives the real limb (docs/design.md §5): the quick start's settings with the ramp
# and the plant drawn per attempt from the spread a real rig shows, then graded on the test suite
# (nominal, payload 30 % heavier and lighter than modelled, two periods more latency, sensor noise,
# the ramp). experiments/robust_nominal.yaml is the same training without the spread, for the table
# beside it. Seeds 101-105 are report seeds: nothing in this file was tuned on them.
# gaitlab run experiments/robust.yaml            (5 seeds; each run ends with its suite)
# gaitlab eval runs/robust/seed=101 --suite      (the suite again, on demand)
extends: quickstart.yaml
name: robust
description: quick start + ramp, trained on a randomized plant, graded on the test suite
gait:
  stance_clearance_m: 0.015   # the ramp's clearance (experiments/paper/fig4_ramp.yaml)
ramp:
  enabled: true
  appear_probability: 0.5
train:
  max_attempts: 600           # the ramp needs 600 attempts (fig4_ramp.yaml)
eval:
  run_suite: true
randomize:
  # The payload a user straps on is weighed to a few percent, but grasp, cables and a shifted mount
  # change what the motors carry: ±30 % covers the suite's heavier and lighter conditions, while the
  # controller model keeps the nominal load.mass_kg (the real limb's model is all there is).
  payload_scale: [0.7, 1.3]
  # Printed or machined links with motor housings and cabling: ±10 % of the CAD masses.
  link_mass_scale: [0.9, 1.1]
  # Gearbox friction differs between units and with temperature and load: published fits give
  # 0.09-0.19 N·m for two AK80-6 units and 0.27 N·m unloaded, about 0.7 N·m at 10 N·m, for an
  # AK80-9 (DFKI and neurobionics regressions); half to twice motor.coulomb_friction_nm covers them.
  friction_scale: [0.5, 2.0]
  # Torque constant tolerance of a BLDC with a current loop: ±10 %.
  torque_scale: [0.9, 1.1]
  # A USB-CAN adapter and a loaded bus add up to a control period (measured through the emulator:
  # p99 command-to-reply 3 ms on a loaded machine); the suite's latency condition is two periods.
  latency_s: [0, 0.01]
  # The encoder's 14 bits (3.8e-4 rad) and the 12-bit velocity's 0.024 rad/s steps, up to twice.
  angle_noise_rad: [0, 0.0004]
  velocity_noise_rad_s: [0, 0.05]
sweep:
  seed: [101, 102, 103, 104, 105]  # report seeds (docs/RESULTS.md): nothing was tuned on them
compare:
  metrics: [completion_rate, tracking_rms_mm, suite.nominal.completion_rate, suite.heavier.completion_rate,
    suite.lighter.completion_rate, suite.latency.completion_rate, suite.noise.completion_rate,
    suite.ramp.completion_rate, suite.nominal.tracking_rms_mm, suite.heavier.tracking_rms_mm,
    suite.lighter.tracking_rms_mm, suite.latency.tracking_rms_mm, suite.noise.tracking_rms_mm,
    suite.ramp.tracking_rms_mm]
