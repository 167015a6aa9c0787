#pragma once
/// `gaitlab compare` (docs/design.md §9): a metric of summary.json grouped by config keys across
/// run folders (app/lab/compare.h).

#include <string>
#include <vector>

namespace app {

struct CompareOptions {
  std::vector<std::string> run_dirs;
  std::string out_dir;
  std::vector<std::string> metrics;
  std::vector<std::string> by;
  std::string against;
  bool no_figures = false;
};
/// `gaitlab compare`: returns the exit code. @throws lab::UsageError for a bad folder or key.
int CompareCommand(const CompareOptions& options);

}  // namespace app
