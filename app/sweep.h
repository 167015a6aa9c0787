#pragma once
/// Sweeps (docs/design.md §7): one experiment file, a grid of runs in parallel processes, then
/// their comparison.

#include "app/lab/experiment.h"
#include "app/run_command.h"

namespace app {

/// Runs every variant of `experiment`'s sweep (or prints their commands with --print-runs, or runs
/// the one named by --variant), then writes the comparison at RUN_DIR/<name>/.
int RunSweep(const schema::Experiment<lab::ExperimentConfig>& experiment,
             const RunOptions& options);

}  // namespace app
