#pragma once
/// The DQN training loop (DESIGN §3, CleanRL-style: one function, top to bottom).

#include <array>
#include <filesystem>
#include <optional>

#include "agent/dqn.h"
#include "app/evaluate.h"
#include "app/experiment.h"

namespace app {

/// What training leaves besides the files (summary.json's training part).
struct TrainResult {
  int attempts = 0;                       ///< attempts run (gait cycles tried)
  long long steps = 0;                    ///< environment steps
  double wall_s = 0.0;                    ///< wall time of the loop, evaluations included, s
  std::optional<int> cycles_to_converge;  ///< attempts before the first converge_window streak
  std::array<long long, sim2d::kNumFailCauses> fail_causes{};  ///< by sim2d::FailCause
};

/// Trains a DQN for `config` and writes RUN_DIR/train.csv, last.ckpt and policy.ckpt (the best
/// greedy policy seen). With `resume`, continues from RUN_DIR/last.ckpt exactly where it was
/// written.
/// @throws agent::CheckpointError for a bad last.ckpt, std::runtime_error for an unwritable folder.
TrainResult Train(const ExperimentConfig& config, const std::filesystem::path& run_dir,
                  bool resume);

/// The greedy DQN policy as a controller.
ControllerStep GreedyController(const agent::Dqn& dqn);

/// Builds the simulated limb and the tracking env of `config` with the env's generator at `seed`.
struct SimTask {
  SimTask(const ExperimentConfig& config, std::uint64_t seed);
  sim2d::SimLimb limb;
  sim2d::TrackingEnv env;
};

/// The seed of the final evaluation's env (ramp draws) for `config`.
std::uint64_t EvalSeed(const ExperimentConfig& config);

/// Evaluates `controller` on a fresh simulated limb (the evaluation seed of `config`).
EvalMetrics EvaluateFresh(const ExperimentConfig& config, const ControllerStep& controller,
                          int cycles, const EvalLog& log = {});

}  // namespace app
