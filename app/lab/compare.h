#pragma once
/// Comparing run folders (`gaitlab compare`, a sweep's table): a metric of summary.json grouped by
/// config keys, the mean over seeds with the 95 % interval of that mean, and the relative change
/// between two configurations (the paper's "optimisation rate"); a warning when the runs differ in
/// keys other than the compared ones.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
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
  /// Every key of its config.yaml, dotted, its value as YAML text (lists in flow style).
  std::map<std::string, std::string> config;
  double completion_rate = 0.0;  ///< summary.json's, for the performance profile (NaN for null)
  /// Each joint's torque limit, N·m (motor.torque_limit_nm × motor.gear_ratio; NaN if absent).
  std::array<double, 3> joint_torque_limit_nm{};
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

/// One config key in which the runs differ: each value and the runs that have it.
struct KeyDifference {
  std::string key;
  std::vector<std::pair<std::string, std::vector<std::filesystem::path>>> values;
};
/// The keys in which `runs` differ apart from the compared ones (`spec.by`, `spec.against`) and
/// those that cannot change a run's numbers or are expected to differ: `seed` (the runs of a group
/// are its seeds), `name`, `description`, `render.*`, `output.*`. A key that a run's config.yaml
/// lacks (written by another version) is compared among the runs that have it.
std::vector<KeyDifference> DifferingKeys(const std::vector<RunRecord>& runs,
                                         const CompareSpec& spec);
/// The warning for `differences`, one line per key: "train.max_attempts: 300 (runs/a), 100
/// (runs/b)"; empty when there are none.
std::string DifferenceWarning(const std::vector<KeyDifference>& differences);

/// The interquartile mean of `values` (NaN skipped): the mean of what is left when ⌊n/4⌋ values are
/// cut off each end of the sorted values (rliable's IQM, scipy's trim_mean at 0.25). NaN for none.
double InterquartileMean(std::vector<double> values);

/// The optimality gap to `target`: the mean over `values` (NaN skipped) of max(0, target − value),
/// how far the runs fall short of the target on average, overshoot not counting. NaN for none.
double OptimalityGap(const std::vector<double>& values, double target);

/// A percentile interval.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};
/// The 95 % stratified-bootstrap interval of the IQM (Agarwal et al. 2021, "Deep RL at the edge of
/// the statistical precipice"): each of `resamples` resamples draws, within each stratum (a task or
/// condition: its runs are its seeds), as many values as it holds with replacement, and takes the
/// IQM of all strata pooled; the interval is the 2.5th and 97.5th percentiles of those IQMs
/// (sorted, the values at ⌊0.025 R⌋ and ⌈0.975 R⌉ − 1). Deterministic in `seed`; NaN skipped.
Interval IqmBootstrapInterval(const std::vector<std::vector<double>>& strata, int resamples,
                              std::uint64_t seed);

/// A table cell: "mean ± h (n)" with h the half-width of the 95 % interval of the mean
/// (render::MeanWithInterval), "mean (1)" for one run, "n/a" for none.
std::string MeanIntervalCell(const std::vector<double>& values);

/// The tails of the completion metrics (each metric of `spec` named completion_rate or
/// <...>.completion_rate), per group and `against` value: tails.md prints a table of the runs (by
/// seed) and their worst, mean, IQM with its 95 % bootstrap interval (one stratum) and optimality
/// gap to issue 23's bar of 0.95 per metric, and the same over every completion metric pooled
/// (stratified by metric); tails.csv holds the statistics. Printed too. Nothing when `spec` has
/// no completion metric.
void WriteTails(const std::vector<RunRecord>& runs, const CompareSpec& spec,
                const std::filesystem::path& out);

/// Writes table.csv, table.md, table.png, WriteTails's files and (unless `no_figures`) the
/// comparison plots into `out`:
/// bars, the torque comparison, the gaits, and from the runs' train.csv the learning curves across
/// seeds and the performance profile of completion. The warning of DifferingKeys goes to stderr
/// and into table.md.
void WriteComparison(const std::vector<RunRecord>& runs, const CompareSpec& spec,
                     const std::filesystem::path& out, bool no_figures);

}  // namespace app::lab
