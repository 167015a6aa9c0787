#pragma once
/// Runs (DESIGN §6): one experiment into a run folder, sweeps of them (DESIGN §5), and the
/// evaluation files every run folder holds.

#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/evaluate.h"
#include "app/experiment.h"
#include "app/trainer.h"

namespace app {

/// Runs one experiment (no sweep) into `run_dir`: train (for controller dqn), evaluate, figures.
int RunSingle(const std::string& name, const std::string& description,
              const ExperimentConfig& config, const std::filesystem::path& run_dir, bool resume,
              bool no_figures);

/// Runs every variant of `experiment`'s sweep (or prints their commands with --print-runs, or runs
/// the one named by --variant), then writes the comparison at RUN_DIR/<name>/.
int RunSweep(const Experiment<ExperimentConfig>& experiment, const RunOptions& options);

/// Logs to the console and to DIR/log.txt (appending, so --resume and eval keep the history).
void LogToRunFolder(const std::filesystem::path& dir);

/// The controller of a run folder: the greedy policy of policy.ckpt, or the IK baseline.
struct LoadedController {
  std::optional<agent::Dqn> dqn;
  ControllerStep step;
};
/// @throws agent::CheckpointError for a missing or bad policy.ckpt.
LoadedController LoadController(const ExperimentConfig& config,
                                const std::filesystem::path& run_dir);

/// summary.json's training part (DESIGN §4) of a training result, or its nulls and zeros.
nlohmann::json TrainingSummary(const std::optional<TrainResult>& result);

/// Evaluates `controller` on `env` for `cycles` cycles and writes OUT/eval.csv, gait.csv,
/// summary.json (with `extra`'s keys: the training part, or the real limb's timing) and the
/// figures.
EvalMetrics WriteEvaluation(sim2d::TrackingEnv& env, const ControllerStep& controller, int cycles,
                            const std::string& name, const ExperimentConfig& config,
                            const std::filesystem::path& out_dir, const nlohmann::json& extra,
                            bool figures);

/// The IK baseline as a controller for `config`.
ControllerStep IkControllerStep(const ExperimentConfig& config);

}  // namespace app
