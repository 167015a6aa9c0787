#pragma once
/// Comparing run folders (`gaitlab compare`, a sweep's table): a metric of summary.json grouped by
/// config keys, mean ± sd over seeds, and the relative change between two configurations (the
/// paper's "optimisation rate").

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace app::lab {

/// What to tabulate. Every key is a dotted experiment key read from each run's config.yaml.
struct CompareSpec {
  /// Metrics of summary.json (docs/design.md §5), one table column group each.
  std::vector<std::string> metrics{"completion_rate", "tracking_rms_mm",    "tracking_max_mm",
                                   "torque_diff_nm",  "cycles_to_converge", "train_wall_s"};
  /// Keys whose values make a row.
  std::vector<std::string> by;
  /// A key whose values make the columns; with two or more values, the relative change of each
  /// value against the first is tabulated too. Empty: none.
  std::string against;
};

/// One run: its folder, its summary's metrics and the config values of the keys asked for.
struct RunRecord {
  std::filesystem::path dir;
  std::map<std::string, double> metrics;  ///< NaN for null
  std::map<std::string, std::string> keys;
};

/// mean, sample standard deviation (0 for one value), n; NaN values are skipped.
struct Stats {
  double mean = 0.0;
  double sd = 0.0;
  int n = 0;
};
Stats ComputeStats(const std::vector<double>& values);

/// Relative change (b − a) / a, in percent.
double RelativeChangePercent(double a, double b);

/// Finds run folders (those holding summary.json) among `dirs` and one level below them.
std::vector<std::filesystem::path> FindRuns(const std::vector<std::filesystem::path>& dirs);

/// Reads each run's summary.json and config.yaml. @throws std::runtime_error naming a bad file,
/// UsageError for a key that no run's config has.
std::vector<RunRecord> ReadRuns(const std::vector<std::filesystem::path>& runs,
                                const CompareSpec& spec);

/// Writes table.csv, table.md, table.png and (unless `no_figures`) the comparison plots into `out`.
void WriteComparison(const std::vector<RunRecord>& runs, const CompareSpec& spec,
                     const std::filesystem::path& out, bool no_figures);

}  // namespace app::lab
