// Evaluations in independent chains (eval.suite_chain_cycles, the validation suite): the limb is
// re-posed after every chain_cycles cycles in a row, and not otherwise while cycles complete.

#include "app/lab/evaluate.h"

#include <vector>

#include <gtest/gtest.h>

#include "app/lab/controllers.h"
#include "app/lab/sim_task.h"

namespace app::lab {
namespace {

// The cycle number (0-based since the last Reset) of every cycle the IK baseline runs.
std::vector<int> CyclesSeen(int cycles, int chain_cycles, EvalMetrics* metrics) {
  ExperimentConfig config;
  config.controller = "ik";
  const ControllerStep ik = IkControllerStep(config);
  std::vector<int> seen;
  const ControllerStep recording = [&](sim2d::TrackingEnv& env, const Eigen::VectorXd& s) {
    const sim2d::StepResult r = ik(env, s);
    if (r.done()) seen.push_back(r.info.cycle);
    return r;
  };
  *metrics = EvaluateFresh(config, recording, cycles, chain_cycles, EvalSeed(config));
  return seen;
}

TEST(EvaluateTest, ChainsRestartAfterChainCycles) {
  EvalMetrics m;
  EXPECT_EQ(CyclesSeen(7, 3, &m), (std::vector<int>{0, 1, 2, 0, 1, 2, 0}));
  EXPECT_EQ(m.cycles, 7);
  EXPECT_EQ(m.completed, 7) << "the IK baseline completes the flat cycloid";
  EXPECT_EQ(CyclesSeen(5, 0, &m), (std::vector<int>{0, 1, 2, 3, 4})) << "0: one chain";
  EXPECT_EQ(CyclesSeen(4, 1, &m), (std::vector<int>{0, 0, 0, 0}));
}

}  // namespace
}  // namespace app::lab
