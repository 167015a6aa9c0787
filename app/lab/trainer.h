#pragma once
/// The DQN training loop (docs/design.md §4, CleanRL-style: one function, top to bottom).

#include <array>
#include <filesystem>
#include <functional>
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
  /// The evaluation callback ended training (a pruned trial): last.ckpt is written, the last
  /// policy was not evaluated again.
  bool stopped_by_callback = false;
  /// The verdict policy.ckpt was kept by: its (worst validation condition's) completion and rms.
  double best_completion = 0.0;
  double best_rms_mm = 0.0;
  /// That policy's torque difference (EvalMetrics::torque_diff_nm) on the evaluation it was kept
  /// by (with train.select_on suite, the suite's first condition), N·m.
  double best_torque_diff_nm = 0.0;
};

/// A greedy evaluation during training, as the best policy is chosen by: this evaluation's verdict
/// and the best one so far (train.select_on: the nominal validation's, or the suite's worst
/// condition's; an evaluation that lost the suite's screen has only its screen's verdict).
struct EvaluationReport {
  int attempt = 0;
  double completion = 0.0;
  double rms_mm = 0.0;
  double torque_diff_nm = 0.0;  ///< N·m (the suite's first condition's with select_on suite)
  double best_completion = 0.0;
  double best_rms_mm = 0.0;
  double best_torque_diff_nm = 0.0;  ///< the best policy's, N·m
};
/// Called after each greedy evaluation during training; false ends training there (a tuner's
/// pruner stops a hopeless trial so). It may throw: training ends with the exception.
using EvaluationCallback = std::function<bool(const EvaluationReport&)>;

/// Trains a DQN for `config` and writes RUN_DIR/train.csv, last.ckpt and policy.ckpt (the best
/// greedy policy seen; with train.select_on `suite`, on the conditions of `suite`, ResolveSuite's;
/// with train.finalists, the best of the screening's finalists graded again on those conditions,
/// finalist_<n>.ckpt and finalists.csv beside it).
/// With `resume`, continues from RUN_DIR/last.ckpt exactly where it was written. A stop request
/// (hw::StopRequested) ends it after the current attempt. With `live`, each attempt, greedy
/// evaluation and (while a page watches) step goes to its page. `on_evaluation`, when given, hears
/// every greedy evaluation during training and may end it.
/// @throws agent::CheckpointError for a bad last.ckpt, std::runtime_error for an unwritable folder.
TrainResult Train(const ExperimentConfig& config, const std::vector<ResolvedSuiteCondition>& suite,
                  const std::filesystem::path& run_dir, bool resume,
                  live::LiveServer* live = nullptr, const EvaluationCallback& on_evaluation = {});

}  // namespace app::lab
