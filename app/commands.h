#pragma once
/// The subcommands of `gaitlab` (DESIGN §7). Each returns the process exit code: 0 done, 1 a
/// failure at run time. Bad usage or config throws (ConfigError, UsageError), which main turns into
/// exit code 2.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace app {

/// A command-line mistake that is not in an experiment file (exit code 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::string experiment;
  std::string out_dir = "runs";
  std::optional<unsigned long long> seed;
  std::vector<std::string> sets;
  int jobs = 0;  ///< 0: the number of cores
  bool resume = false;
  bool no_figures = false;
  bool list_keys = false;
  bool list_keys_markdown = false;
  bool print_runs = false;
  std::optional<std::string> variant;  ///< run only this variant of the sweep
};
int RunCommand(const RunOptions& options);

struct EvalOptions {
  std::string run_dir;
  std::optional<int> cycles;
  std::vector<std::string> sets;
  bool no_figures = false;
};
int EvalCommand(const EvalOptions& options);

struct CompareOptions {
  std::vector<std::string> run_dirs;
  std::string out_dir;
  std::vector<std::string> metrics;
  std::vector<std::string> by;
  std::string against;
  bool no_figures = false;
};
int CompareCommand(const CompareOptions& options);

struct PoseOptions {
  std::string experiment;  ///< empty: the defaults
  std::string q_deg;       ///< "A,B,C"
  std::optional<double> load_kg;
  std::vector<std::string> sets;
};
int PoseCommand(const PoseOptions& options);

struct EmulateOptions {
  std::string experiment;
  std::string bus;
  double drop = 0.0;
  double delay_ms = 0.0;
  double garble = 0.0;
  std::optional<double> silent_after_s;
  std::optional<double> duration_s;
  std::vector<std::string> sets;
};
int EmulateCommand(const EmulateOptions& options);

struct RealOptions {
  std::string run_dir;
  std::string bus;
  bool dry_run = false;
  bool step = false;
  int cycles = 1;
  std::string out_dir;
  std::vector<std::string> sets;
};
int RealCommand(const RealOptions& options);

}  // namespace app
