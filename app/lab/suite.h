#pragma once
/// The test suite (docs/design.md §5): named conditions, each a set of key overrides, run on seeds
/// of their own for the best policy (policy.ckpt) and the last one (last.ckpt). Reported numbers
/// come from here, apart from the validation episodes that chose the best policy.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/lab/evaluate.h"
#include "app/lab/experiment.h"

namespace app::lab {

/// The experiment's eval.suite, or when it has none the default suite: nominal; the payload 30 %
/// heavier and 30 % lighter than the controllers' model; two more control periods of latency;
/// sensor noise a real rig shows (2e-4 rad, 0.05 rad/s); the random ramp.
std::vector<schema::SweepVariant> SuiteConditions(
    const schema::Experiment<ExperimentConfig>& experiment);

/// A condition with its overrides applied to the experiment's config.
struct SuiteCondition {
  std::string name;
  ExperimentConfig config;
};
/// SuiteConditions(experiment), resolved. @throws ConfigError for a condition's bad override.
std::vector<SuiteCondition> ResolveSuite(const schema::Experiment<ExperimentConfig>& experiment);

/// One condition's metrics, for the best policy and (when the run folder has last.ckpt) the last.
struct SuiteResult {
  std::string condition;
  EvalMetrics best;
  std::optional<EvalMetrics> last;
};

/// Runs every condition for eval.suite_cycles cycles on SuiteSeed(config, i).
/// @throws schema::ConfigError for a condition's bad override, agent::CheckpointError for a bad
/// policy.
std::vector<SuiteResult> RunSuite(const schema::Experiment<ExperimentConfig>& experiment,
                                  const std::filesystem::path& run_dir);

/// Writes RUN_DIR/suite.csv and suite.md, adds `suite.<condition>.<metric>` (best policy) and
/// `suite_last.<condition>.<metric>` to RUN_DIR/summary.json, and logs the table.
void WriteSuite(const std::vector<SuiteResult>& results, const std::filesystem::path& run_dir);

}  // namespace app::lab
