#pragma once
/// The test suite (docs/design.md §5): named conditions, each a set of key overrides, run on seeds
/// of their own for the best policy (policy.ckpt) and the last one (last.ckpt), each graded pass or
/// FAIL against eval.suite_pass. Reported numbers come from here, apart from the validation
/// episodes that chose the best policy.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/lab/evaluate.h"
#include "app/lab/experiment.h"

namespace app::lab {

/// One condition of the suite: its name, what it is in words, and the keys it sets.
struct SuiteCondition {
  std::string name;
  /// In words, with its sizes: "payload 30 % heavier than the controllers' model (3.9 kg against
  /// 3 kg)". A condition of the experiment file's eval.suite is defined by its keys' docs.
  std::string definition;
  std::vector<schema::Assignment> overrides;
};

/// The experiment's eval.suite, or when it has none the default suite: nominal; the payload 30 %
/// heavier and 30 % lighter than the controllers' model; two more control periods of latency;
/// sensor noise a real rig shows (2e-4 rad, 0.05 rad/s); the random ramp.
std::vector<SuiteCondition> SuiteConditions(const schema::Experiment<ExperimentConfig>& experiment);

/// A condition with its overrides applied to the experiment's config.
struct ResolvedSuiteCondition {
  SuiteCondition condition;
  ExperimentConfig config;
};
/// SuiteConditions(experiment), resolved. @throws ConfigError for a condition's bad override.
std::vector<ResolvedSuiteCondition> ResolveSuite(
    const schema::Experiment<ExperimentConfig>& experiment);

/// One condition's metrics, for the best policy and (when the run folder has last.ckpt) the last.
struct SuiteResult {
  SuiteCondition condition;
  std::uint64_t seed = 0;  ///< the episodes' seed, SuiteSeed(config, condition index)
  EvalMetrics best;
  std::optional<EvalMetrics> last;
};

/// Runs every condition for eval.suite_cycles cycles (chains of at most eval.suite_chain_cycles)
/// on SuiteSeed(config, i).
/// @throws schema::ConfigError for a condition's bad override, agent::CheckpointError for a bad
/// policy.
std::vector<SuiteResult> RunSuite(const schema::Experiment<ExperimentConfig>& experiment,
                                  const std::filesystem::path& run_dir);

/// `m` passes `pass`: completion at least its minimum and tracking rms at most its maximum.
bool SuitePasses(const EvalMetrics& m, const SuitePassConfig& pass);

/// suite.md: the thresholds, a table of each condition and policy with its cycles, seed, metrics
/// and pass/FAIL, and each condition's definition and overrides.
std::string SuiteMarkdown(const std::vector<SuiteResult>& results, const ExperimentConfig& config);

/// Writes RUN_DIR/suite.csv (with `pass` 0/1) and suite.md, adds `suite.<condition>.<metric>`
/// (best policy) and `suite_last.<condition>.<metric>` (with `pass`) to RUN_DIR/summary.json, and
/// logs the table.
void WriteSuite(const std::vector<SuiteResult>& results, const ExperimentConfig& config,
                const std::filesystem::path& run_dir);

}  // namespace app::lab
