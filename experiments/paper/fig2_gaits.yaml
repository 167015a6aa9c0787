# Figure 2: the designed gaits, normal and with the random ramp, drawn without training.
# The IK baseline walks them so that each run folder holds the gait (and the re-planned one over the ramp).
# gaitlab run experiments/paper/fig2_gaits.yaml   → runs/fig2_gaits/gaits.png
extends: base.yaml
name: fig2_gaits
description: the designed gaits, normal and over the random ramp (IK, no training)
controller: ik
ramp:
  appear_probability: 1.0
eval:
  cycles: 2
sweep:
  ramp.enabled: [false, true]
compare:
  metrics: [completion_rate, tracking_rms_mm]
  by: [ramp.enabled]
