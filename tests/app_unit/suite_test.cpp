// suite.md says what each condition is, what it ran and whether it passed eval.suite_pass.

#include "app/lab/suite.h"

#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace app::lab {
namespace {

EvalMetrics Metrics(int cycles, double completion, double rms_mm) {
  EvalMetrics m;
  m.cycles = cycles;
  m.completion_rate = completion;
  m.tracking_rms_mm = rms_mm;
  return m;
}

// The table row of `condition` and `policy`, split into its cells.
std::vector<std::string> Row(const std::string& md, const std::string& condition,
                             const std::string& policy) {
  std::istringstream lines(md);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("| " + condition + " | " + policy + " |", 0) != 0) continue;
    std::vector<std::string> cells;
    std::istringstream parts(line.substr(1));
    std::string cell;
    while (std::getline(parts, cell, '|')) cells.push_back(cell.substr(1, cell.size() - 2));
    return cells;
  }
  ADD_FAILURE() << "no row " << condition << "/" << policy << " in\n" << md;
  return {};
}

TEST(SuiteTest, DefaultConditionsAreDefinedInWordsWithTheirSizes) {
  schema::Experiment<ExperimentConfig> experiment;
  experiment.config.load.mass_kg = 3.0;
  experiment.config.motor.latency_s = 0.0;
  experiment.config.sim.control_period_s = 0.01;
  const std::vector<SuiteCondition> conditions = SuiteConditions(experiment);
  ASSERT_EQ(conditions.size(), 6u);
  EXPECT_EQ(conditions[1].name, "heavier");
  EXPECT_EQ(conditions[1].definition,
            "payload 30 % heavier than the controllers' model (3.9 kg against 3 kg)");
  ASSERT_EQ(conditions[1].overrides.size(), 2u);
  EXPECT_EQ(conditions[1].overrides[0].key, "load.mass_kg");
  EXPECT_EQ(conditions[1].overrides[0].value, "3.9");
  EXPECT_EQ(conditions[3].definition,
            "command latency 2 control periods longer (20 ms against 0 ms)");
  EXPECT_TRUE(conditions[0].overrides.empty());
}

TEST(SuiteTest, AConditionOfTheFileIsDefinedByItsKeysDocs) {
  schema::Experiment<ExperimentConfig> experiment;
  experiment.suite = {{"payload5", {{"load.mass_kg", "5"}}}};
  const std::vector<SuiteCondition> conditions = SuiteConditions(experiment);
  ASSERT_EQ(conditions.size(), 1u);
  EXPECT_EQ(conditions[0].name, "payload5");
  EXPECT_NE(conditions[0].definition.find(": 5 kg"), std::string::npos) << conditions[0].definition;
}

TEST(SuiteTest, EachRowPassesOrFailsAgainstTheThresholds) {
  ExperimentConfig config;
  config.seed = 101;
  config.eval.suite_pass.min_completion_rate = 0.9;
  config.eval.suite_pass.max_tracking_rms_mm = 2.0;
  const SuiteCondition nominal{"nominal", "the experiment as trained and evaluated", {}};
  const SuiteCondition heavier{"heavier", "payload 30 % heavier", {{"load.mass_kg", "3.9"}}};
  std::vector<SuiteResult> results;
  results.push_back({nominal, 1234567, Metrics(10, 1.0, 0.5), Metrics(10, 0.8, 0.6)});
  results.push_back({heavier, 7654321, Metrics(10, 0.9, 2.5), std::nullopt});

  const std::string md = SuiteMarkdown(results, config);
  // condition, policy, cycles, seed, five metrics, pass.
  const std::vector<std::string> best = Row(md, "nominal", "best");
  ASSERT_EQ(best.size(), 10u) << md;
  EXPECT_EQ(best[2], "10");
  EXPECT_EQ(best[3], "1234567");
  EXPECT_EQ(best[9], "pass");
  EXPECT_EQ(Row(md, "nominal", "last").back(), "FAIL");  // completion 0.8 < 0.9
  EXPECT_EQ(Row(md, "heavier", "best").back(), "FAIL");  // 2.5 mm > 2 mm
  EXPECT_NE(md.find("1 of 3 rows pass"), std::string::npos) << md;
  // The thresholds and the experiment's seed are stated, the conditions defined with their keys.
  EXPECT_NE(md.find("`completion_rate` ≥ 0.9 and `tracking_rms_mm` ≤ 2 mm"), std::string::npos)
      << md;
  EXPECT_NE(md.find("seed 101"), std::string::npos) << md;
  EXPECT_NE(md.find("| heavier | payload 30 % heavier | `load.mass_kg=3.9` |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| nominal | the experiment as trained and evaluated | none |"),
            std::string::npos)
      << md;

  // At the boundary a row passes: the thresholds are inclusive.
  EXPECT_TRUE(SuitePasses(Metrics(10, 0.9, 2.0), config.eval.suite_pass));
  EXPECT_FALSE(SuitePasses(Metrics(10, 0.89, 2.0), config.eval.suite_pass));
}

}  // namespace
}  // namespace app::lab
