#pragma once
/// The controllers an evaluation can run: the greedy DQN policy and the IK baseline.

#include "agent/dqn.h"
#include "app/lab/evaluate.h"
#include "app/lab/experiment.h"

namespace app::lab {

/// The greedy DQN policy as a controller; `dqn` must outlive it.
ControllerStep GreedyController(const agent::Dqn& dqn);

/// The damped-least-squares IK baseline of `config` as a controller.
ControllerStep IkControllerStep(const ExperimentConfig& config);

}  // namespace app::lab
