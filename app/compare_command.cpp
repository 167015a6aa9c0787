#include "app/compare_command.h"

#include <filesystem>

#include "app/lab/compare.h"

namespace app {

namespace fs = std::filesystem;

int CompareCommand(const CompareOptions& options) {
  lab::CompareSpec spec;
  if (!options.metrics.empty()) spec.metrics = options.metrics;
  spec.by = options.by;
  spec.against = options.against;
  std::vector<fs::path> dirs(options.run_dirs.begin(), options.run_dirs.end());
  const std::vector<fs::path> runs = lab::FindRuns(dirs);
  lab::WriteComparison(lab::ReadRuns(runs, spec), spec,
                       options.out_dir.empty() ? fs::path(".") : fs::path(options.out_dir),
                       options.no_figures);
  return 0;
}

}  // namespace app
