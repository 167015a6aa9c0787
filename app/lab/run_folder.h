#pragma once
/// The run folder (docs/design.md §6, columns in docs/run-folder.md): its log, its evaluation files
/// and summary.json, and the controller it holds. Every file is written atomically
/// (base::WriteFileAtomic).

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "agent/dqn.h"
#include "app/lab/evaluate.h"
#include "app/lab/experiment.h"
#include "app/lab/trainer.h"

namespace app::lab {

/// A summary.json or config.yaml larger than this is refused unread.
inline constexpr std::uint64_t kMaxRunFileBytes = std::uint64_t{16} << 20;

/// Logs to the console and to DIR/log.txt (appending, so --resume and eval keep the history).
void LogToRunFolder(const std::filesystem::path& dir);

/// summary.json's evaluation part (docs/design.md §5): `m` under its keys, NaN as null.
nlohmann::json EvalMetricsJson(const EvalMetrics& m);

/// summary.json's training part (docs/design.md §5) of a training result, or its nulls and zeros.
nlohmann::json TrainingSummary(const std::optional<TrainResult>& result);

/// The controller of a run folder: the greedy policy of `checkpoint` (policy.ckpt, the best; or
/// last.ckpt, the last), or the IK baseline. The step
/// keeps what it needs alive, so the struct may be copied and moved freely.
struct LoadedController {
  ControllerStep step;
};
/// @throws agent::CheckpointError for a missing or bad policy.ckpt, UsageError for one that does
/// not fit the experiment (CheckPolicyFits).
LoadedController LoadController(const ExperimentConfig& config,
                                const std::filesystem::path& run_dir,
                                const std::string& checkpoint = "policy.ckpt");

/// The policy `dqn` (read from `checkpoint`) fits `config`'s task: its network takes this state and
/// gives one value per action. A policy trained with other state options or action levels would
/// act on the wrong inputs or outputs. @throws UsageError naming both shapes and the keys.
void CheckPolicyFits(const agent::Dqn& dqn, const ExperimentConfig& config,
                     const std::filesystem::path& checkpoint);

/// Evaluates `controller` on `env` for `cycles` cycles and writes OUT/eval.csv, gait.csv,
/// summary.json (with `extra`'s keys: the training part, or the real limb's timing) and the
/// figures. When the evaluation throws (the real limb stopped), eval.csv and gait.csv keep the
/// steps run so far and the exception goes on.
EvalMetrics WriteEvaluation(sim2d::TrackingEnv& env, const ControllerStep& controller, int cycles,
                            const std::string& name, const ExperimentConfig& config,
                            const std::filesystem::path& out_dir, const nlohmann::json& extra,
                            bool figures);

}  // namespace app::lab
