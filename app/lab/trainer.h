#pragma once
/// The DQN training loop (docs/design.md §4, CleanRL-style: one function, top to bottom).

#include <array>
#include <filesystem>
#include <optional>

#include "app/lab/experiment.h"
#include "app/lab/suite.h"
#include "sim2d/tracking_env.h"

namespace app::live {
class LiveServer;
}  // namespace app::live

namespace app::lab {

/// What training leaves besides the files (summary.json's training part).
struct TrainResult {
  int attempts = 0;                       ///< attempts run (gait cycles tried)
  long long steps = 0;                    ///< environment steps
  double wall_s = 0.0;                    ///< wall time of the loop, evaluations included, s
  std::optional<int> cycles_to_converge;  ///< attempts before the first converge_window streak
  /// The attempt of the first greedy evaluation that completed every cycle within
  /// train.accurate_rms_mm.
  std::optional<int> first_accurate_attempt;
  std::array<long long, sim2d::kNumFailCauses> fail_causes{};  ///< by sim2d::FailCause
  /// A stop was requested (SIGINT, SIGTERM): training ended after the attempt in progress, with
  /// last.ckpt written, and the best policy was not evaluated again.
  bool interrupted = false;
};

/// Trains a DQN for `config` and writes RUN_DIR/train.csv, last.ckpt and policy.ckpt (the best
/// greedy policy seen; with train.select_on `suite`, on the conditions of `suite`, ResolveSuite's;
/// with train.finalists, the best of the screening's finalists graded again on those conditions,
/// finalist_<n>.ckpt and finalists.csv beside it).
/// With `resume`, continues from RUN_DIR/last.ckpt exactly where it was written. A stop request
/// (hw::StopRequested) ends it after the current attempt. With `live`, each attempt, greedy
/// evaluation and (while a page watches) step goes to its page.
/// @throws agent::CheckpointError for a bad last.ckpt, std::runtime_error for an unwritable folder.
TrainResult Train(const ExperimentConfig& config, const std::vector<ResolvedSuiteCondition>& suite,
                  const std::filesystem::path& run_dir, bool resume,
                  live::LiveServer* live = nullptr);

}  // namespace app::lab
