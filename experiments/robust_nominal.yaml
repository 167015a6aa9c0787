# experiments/robust.yaml without the randomized plant: the same ramp, budget, seeds and test suite,
# trained on the nominal motor, payload and sensors only, so the suite shows what the spread buys.
# gaitlab run experiments/robust_nominal.yaml
extends: robust.yaml
name: robust_nominal
description: robust.yaml trained on the nominal plant (no randomization), graded on the same suite
randomize:
  payload_scale: [1, 1]
  link_mass_scale: [1, 1]
  friction_scale: [1, 1]
  torque_scale: [1, 1]
  latency_s: [0, 0]
  angle_noise_rad: [0, 0]
  velocity_noise_rad_s: [0, 0]
