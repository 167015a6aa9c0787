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
#include "render/run_figures.h"

namespace app::lab {

/// A summary.json or config.yaml larger than this is refused unread.
inline constexpr std::uint64_t kMaxRunFileBytes = std::uint64_t{16} << 20;
/// Arrays and objects nested in one another in a run folder's JSON: summary.json nests 3 deep.
/// Deeper input is refused as it is read (a deep one would crash or grow when written again).
inline constexpr int kMaxRunJsonDepth = 32;

/// `text`, JSON, parsed with its nesting bounded by kMaxRunJsonDepth. @throws UsageError naming
/// `source` (a file, or what holds the text) for text that is not JSON or nests deeper.
nlohmann::json ParseRunJson(const std::string& text, const std::string& source);
/// The JSON file `path` of a run folder, read bounded (kMaxRunFileBytes) and parsed as
/// ParseRunJson parses. @throws base::FileError, UsageError.
nlohmann::json ReadRunJson(const std::filesystem::path& path);

/// Whether `dir` holds a run: a config.yaml, train.csv, last.ckpt, policy.ckpt or summary.json.
bool HoldsRun(const std::filesystem::path& dir);

/// The one writer of a run folder: holds an exclusive lock on the folder (flock) while alive, so a
/// second gaitlab cannot write into it at the same time, and removes the temporaries
/// (base::TemporaryPath's `.NAME.tmpPID.EXT`) that a killed writer left (under the lock no live
/// writer has one). @throws std::runtime_error when another process holds the folder.
class RunFolderLock {
 public:
  explicit RunFolderLock(const std::filesystem::path& dir);
  ~RunFolderLock();
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// Logs to the console and to DIR/log.txt (appending, so --resume and eval keep the history).
void LogToRunFolder(const std::filesystem::path& dir);
/// Writes `message` as an error into the run folder's log.txt only, once LogToRunFolder opened it
/// (main prints it on the console): the error that ends a command stays on record beside its run.
void LogErrorToRunFolder(const std::string& message);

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

/// The drives of `config` (an experiment about to drive motors) are those the policy was trained
/// for (`trained`, the run folder's own experiment, read from `trained_file`): the same protocol
/// (real.protocol, whose wire the training's plant simulated) and motor.model (the drive's law),
/// unless `config` says the motor model matches (real.motor_model_matches). @throws UsageError
/// naming both drives.
void CheckDriveFits(const ExperimentConfig& trained, const ExperimentConfig& config,
                    const std::filesystem::path& trained_file);

/// What the run folder's figures say of where the evaluation ran: `source` ("simulation",
/// "emulator", "real limb") in the torque figure's title, and each joint's torque limit (the
/// motor's limit times its gear ratio, motor.*) drawn as ± lines.
render::RunContext FigureContext(const ExperimentConfig& config, const std::string& source);

/// Evaluates `controller` on `env` for `cycles` cycles and writes OUT/eval.csv and gait.csv. When
/// the evaluation throws (the real limb stopped), they keep the steps run so far and the exception
/// goes on.
EvalMetrics EvaluateToCsv(sim2d::TrackingEnv& env, const ControllerStep& controller, int cycles,
                          const ExperimentConfig& config, const std::filesystem::path& out_dir);

/// What summary.json says of an evaluation: `extra`'s keys (the training part, or the real limb's),
/// the run's name, seed, controller, load and version, and the metrics.
nlohmann::json EvalSummary(const std::string& name, const ExperimentConfig& config,
                           const EvalMetrics& m, const nlohmann::json& extra);

/// EvaluateToCsv, then OUT/summary.json (EvalSummary with `extra`) and the figures.
EvalMetrics WriteEvaluation(sim2d::TrackingEnv& env, const ControllerStep& controller, int cycles,
                            const std::string& name, const ExperimentConfig& config,
                            const std::filesystem::path& out_dir, const nlohmann::json& extra,
                            bool figures);

}  // namespace app::lab
