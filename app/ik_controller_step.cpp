// The IK baseline (issue 7) as a controller of the evaluation loop.

#include <memory>

#include "app/run.h"
#include "sim2d/ik_controller.h"

namespace app {

ControllerStep IkControllerStep(const ExperimentConfig& config) {
  auto ik = std::make_shared<sim2d::IkController>(
      config.limb, config.load, config.terrain.gravity_m_s2, config.task.actions, config.ik);
  // The reference restarts with every cycle: after the env's Reset and after ContinueNextCycle,
  // that is at the first step after an episode ended.
  auto restart = std::make_shared<bool>(true);
  return [ik, restart](sim2d::TrackingEnv& env, const Eigen::VectorXd&) {
    if (*restart) ik->Reset(env);
    sim2d::StepResult r = env.StepCommand(ik->Command(env));
    *restart = r.done();
    return r;
  };
}

}  // namespace app
