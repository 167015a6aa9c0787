# The best trial of study torque_7kg_torque (gaitlab tune): trial 5, objective 0.0 (the worst seed's torque-difference reduction against the seed without the term (validation completion ≥ 1) over seeds 1 2 3).
# Committed from runs/tune/torque_7kg_torque/best.yaml (docs/RESULTS.md, "The torque term chosen by gaitlab
# tune"), its extends: made relative to this folder.
extends: torque_7kg.yaml
name: torque_7kg_torque_best
reward.torque_balance: 0.6870414912514402
train.torque_ramp_attempts: 171
train.torque_start: accurate
