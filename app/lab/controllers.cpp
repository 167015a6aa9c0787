#include "app/lab/controllers.h"

#include <memory>
#include <vector>

#include "sim2d/ik_controller.h"

namespace app::lab {

ControllerStep GreedyController(const agent::Dqn& dqn) {
  // One state buffer per controller: the greedy step allocates nothing.
  auto state = std::make_shared<std::vector<float>>();
  return [&dqn, state](sim2d::TrackingEnv& env, const Eigen::VectorXd& s) {
    state->resize(s.size());
    for (Eigen::Index i = 0; i < s.size(); ++i) (*state)[i] = static_cast<float>(s[i]);
    return env.Step(dqn.ActGreedy(*state));
  };
}

ControllerStep IkControllerStep(const ExperimentConfig& config) {
  auto ik =
      std::make_shared<sim2d::IkController>(config.limb, config.load, config.terrain.gravity_m_s2,
                                            config.motor, config.task.actions, config.ik);
  // The reference restarts with every cycle: after the env's Reset and after ContinueNextCycle,
  // that is at the first step after an episode ended.
  auto restart = std::make_shared<bool>(true);
  const bool impedance = config.ik.command == "impedance";
  return [ik, restart, impedance](sim2d::TrackingEnv& env, const Eigen::VectorXd&) {
    if (*restart) ik->Reset(env);
    sim2d::StepResult r =
        impedance ? env.StepReference(ik->Reference(env)) : env.StepCommand(ik->Command(env));
    *restart = r.done();
    return r;
  };
}

}  // namespace app::lab
