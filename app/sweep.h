#pragma once
/// Sweeps (DESIGN §5): one experiment file with a `sweep:` map becomes a grid of runs.

#include <filesystem>

#include "app/commands.h"
#include "app/evaluate.h"
#include "app/experiment.h"

namespace app {

/// Runs one experiment (no sweep) into `run_dir`: train (for controller dqn), evaluate, figures.
int RunSingle(const std::string& name, const std::string& description,
              const ExperimentConfig& config, const std::filesystem::path& run_dir, bool resume,
              bool no_figures);

/// Runs every variant of `experiment`'s sweep (or prints their commands with --print-runs, or runs
/// the one named by --variant), then writes the comparison at RUN_DIR/<name>/.
int RunSweep(const Experiment<ExperimentConfig>& experiment, const RunOptions& options);

/// The IK baseline as a controller for `config`.
ControllerStep IkControllerStep(const ExperimentConfig& config);

}  // namespace app
