# The quick start on the default motor (AK80-9), on 5 report seeds: the AK80-9 side of the actuator
# comparison in docs/RESULTS.md (experiments/motors/quickstart_stiff.yaml is the other side).
# gaitlab run experiments/motors/quickstart_ak80.yaml
extends: ../quickstart.yaml
name: quickstart_ak80
render:
  video: false
sweep:
  seed: [101, 102, 103, 104, 105]  # report seeds (docs/RESULTS.md): nothing was tuned on them
compare:
  metrics: [completion_rate, tracking_rms_mm, tracking_max_mm, torque_diff_nm, torque_ripple_nm, train_wall_s]
