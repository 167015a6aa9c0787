#pragma once
/// `gaitlab tune` (docs/tuning.md): a study of an experiment's keys over a search space, on Optuna.
/// The experiment and the space are checked here; the study loop runs in the Python module's
/// interpreter (python/gaitlab/tune.py), which trains through the module; then this draws the
/// report, writes best.yaml and runs it on the report seeds.

#include <string>

namespace app {

struct TuneOptions {
  std::string experiment;
  std::string space;
  /// The study's size: workers run trials until it holds this many that did not fail (0: only
  /// the report, from the trials stored).
  int trials = 20;
  std::string storage;  ///< empty: sqlite:///OUT/study.db
  std::string study;    ///< empty: EXPERIMENT-NAME_SPACE-STEM
  std::string out_dir;  ///< empty: runs/tune/STUDY
  bool no_final_run = false;
  int jobs = 0;  ///< the final run's parallel processes (0: the number of cores)
};

/// @throws schema::ConfigError, lab::UsageError for a bad experiment, space or flag (nothing
/// written); returns the study loop's exit code when it fails (2: a bad storage or study).
int TuneCommand(const TuneOptions& options);

}  // namespace app
