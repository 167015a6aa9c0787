# The experiment experiments/tune/torque.yaml tunes: Table 1's heaviest load (7 kg, where the hand-chosen
# load-following term gave -10.7 % on tuning seeds 1-3 and -3.2 % on the report seeds) with the torque term on.
#   gaitlab tune experiments/tune/torque_7kg.yaml --space experiments/tune/torque.yaml --trials 20
extends: ../paper/base.yaml
name: torque_7kg
description: 7 kg, load-following torque term on, its weight and schedule to choose
load:
  mass_kg: 7
reward:
  torque_mode: relative
  torque_balance: 2  # the hand-chosen weight (experiments/study_torque_relative.yaml)
render:
  video: false
output:
  figures: false
