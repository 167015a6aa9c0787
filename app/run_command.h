#pragma once
/// `gaitlab run` and `gaitlab eval` (docs/design.md §9): an experiment file in, a run folder out.
/// Each command returns the process exit code (0 done, 1 a failure at run time); bad usage or
/// config throws (schema::ConfigError, lab::UsageError), which main turns into exit code 2.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/lab/experiment.h"
#include "app/live/live_options.h"

namespace app::live {
class LiveServer;
}  // namespace app::live

namespace app {

struct RunOptions {
  std::string experiment;
  std::string out_dir = "runs";
  std::optional<std::string> seed;  ///< checked as the `seed` key
  std::vector<std::string> sets;
  int jobs = 0;  ///< 0: the number of cores
  bool resume = false;
  bool no_figures = false;
  bool list_keys = false;
  bool list_keys_markdown = false;
  bool print_runs = false;
  std::optional<std::string> variant;  ///< run only this variant of the sweep
  live::LiveOptions live;              ///< --live, --live-bind
};
int RunCommand(const RunOptions& options);

struct EvalOptions {
  std::string run_dir;
  std::optional<int> cycles;
  std::vector<std::string> sets;
  bool no_figures = false;
  bool suite = false;  ///< run the test suite (eval.suite) instead of the final evaluation
  live::LiveOptions live;
};
int EvalCommand(const EvalOptions& options);

/// Runs one experiment (no sweep) into `run_dir`: train (for controller dqn), evaluate, figures.
/// Everything a run needs (the gait, the home posture, a policy to evaluate or a run to resume) is
/// checked before anything is written. SIGINT or SIGTERM ends training after the current attempt
/// with last.ckpt written; `resume_command` is the line the log then gives to continue.
/// @throws lab::UsageError, schema::ConfigError for bad input (nothing written).
/// With `live`, serves its page from the start (docs/design.md §13).
int RunSingle(const schema::Experiment<lab::ExperimentConfig>& experiment,
              const std::filesystem::path& run_dir, bool resume, bool no_figures,
              const std::string& resume_command, live::LiveServer* live = nullptr);

/// The `gaitlab run` arguments that repeat `options` (experiment, --out, --set, --seed,
/// --no-figures, --resume), for a child process or a line to copy.
std::vector<std::string> RunArgs(const RunOptions& options);
/// `args` as one shell-quoted command line, `gaitlab` first.
std::string ShellCommand(const std::vector<std::string>& args);

}  // namespace app
