# The same quick start and seeds on the first version's stiff servo (experiments/motors/stiff_servo.yaml):
# what the actuator changes in accuracy, torque difference and ripple.
# gaitlab run experiments/motors/quickstart_stiff.yaml
extends: [quickstart_ak80.yaml, stiff_servo.yaml]
name: quickstart_stiff
