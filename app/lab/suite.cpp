#include "app/lab/suite.h"

#include <cmath>
#include <sstream>

#include <spdlog/spdlog.h>

#include "app/lab/run_folder.h"
#include "app/lab/sim_task.h"
#include "base/files.h"
#include "render/csv.h"

namespace app::lab {
namespace {

namespace fs = std::filesystem;

// The default conditions' sizes (docs/design.md §5).
constexpr double kPayloadError = 0.3;
constexpr int kExtraLatencyPeriods = 2;
constexpr double kAngleNoise_rad = 2e-4;
constexpr double kVelocityNoise_rad_s = 0.05;

// The metrics a suite reports, with their summary.json names.
const std::vector<std::string> kMetrics = {"completion_rate", "tracking_rms_mm", "tracking_max_mm",
                                           "torque_diff_nm", "torque_ripple_nm"};

std::vector<double> MetricValues(const EvalMetrics& m) {
  return {m.completion_rate, m.tracking_rms_mm, m.tracking_max_mm, m.torque_diff_nm,
          m.torque_ripple_nm};
}

nlohmann::json MetricsJson(const EvalMetrics& m) {
  nlohmann::json j;
  const std::vector<double> values = MetricValues(m);
  for (std::size_t k = 0; k < kMetrics.size(); ++k) j[kMetrics[k]] = values[k];
  return j;
}

}  // namespace

std::vector<schema::SweepVariant> SuiteConditions(
    const schema::Experiment<ExperimentConfig>& experiment) {
  if (!experiment.suite.empty()) return experiment.suite;
  const ExperimentConfig& c = experiment.config;
  const double model_kg = c.load.Modelled().mass_kg;
  auto number = [](double x) { return base::FormatNumber(x); };
  return {
      {"nominal", {}},
      {"heavier",
       {{"load.mass_kg", number((1 + kPayloadError) * model_kg)},
        {"load.model_mass_kg", number(model_kg)}}},
      {"lighter",
       {{"load.mass_kg", number((1 - kPayloadError) * model_kg)},
        {"load.model_mass_kg", number(model_kg)}}},
      {"latency",
       {{"motor.latency_s",
         number(c.motor.latency_s + kExtraLatencyPeriods * c.sim.control_period_s)}}},
      {"noise",
       {{"sensor.angle_noise_rad", number(kAngleNoise_rad)},
        {"sensor.velocity_noise_rad_s", number(kVelocityNoise_rad_s)}}},
      {"ramp", {{"ramp.enabled", "true"}}},
  };
}

std::vector<SuiteCondition> ResolveSuite(const schema::Experiment<ExperimentConfig>& experiment) {
  std::vector<SuiteCondition> resolved;
  for (const schema::SweepVariant& condition : SuiteConditions(experiment)) {
    SuiteCondition c{condition.name, experiment.config};
    ExperimentSchema().ApplyAssignments(c.config, condition.assignments,
                                        "eval.suite." + condition.name);
    resolved.push_back(std::move(c));
  }
  return resolved;
}

std::vector<SuiteResult> RunSuite(const schema::Experiment<ExperimentConfig>& experiment,
                                  const fs::path& run_dir) {
  const std::vector<SuiteCondition> conditions = ResolveSuite(experiment);
  const bool has_last = fs::exists(run_dir / "last.ckpt");
  std::vector<SuiteResult> results;
  for (std::size_t i = 0; i < conditions.size(); ++i) {
    const ExperimentConfig& config = conditions[i].config;
    const std::uint64_t seed = SuiteSeed(experiment.config, static_cast<int>(i));
    const int cycles = experiment.config.eval.suite_cycles;
    const int chain = experiment.config.eval.suite_chain_cycles;
    SuiteResult r{conditions[i].name, {}, std::nullopt};
    r.best = EvaluateFresh(config, LoadController(config, run_dir).step, cycles, chain, seed);
    if (has_last && config.controller == "dqn") {
      const LoadedController last = LoadController(config, run_dir, "last.ckpt");
      r.last = EvaluateFresh(config, last.step, cycles, chain, seed);
    }
    results.push_back(std::move(r));
  }
  return results;
}

void WriteSuite(const std::vector<SuiteResult>& results, const fs::path& run_dir) {
  std::vector<std::string> header = {"condition", "policy"};
  header.insert(header.end(), kMetrics.begin(), kMetrics.end());
  render::CsvWriter csv(header);
  std::ostringstream md;
  md << "| condition | policy |";
  for (const std::string& m : kMetrics) md << " " << m << " |";
  md << "\n|---|---|";
  for (std::size_t k = 0; k < kMetrics.size(); ++k) md << "---:|";
  md << "\n";
  nlohmann::json summary = nlohmann::json::parse(
      base::ReadFileBounded(run_dir / "summary.json", kMaxRunFileBytes, "summary"));
  nlohmann::json best, last;
  auto row = [&](const std::string& condition, const char* policy, const EvalMetrics& m) {
    csv.Row().Add(condition).Add(policy);
    md << "| " << condition << " | " << policy << " |";
    for (const double v : MetricValues(m)) {
      csv.Add(v);
      md << " " << base::FormatNumber(std::round(v * 1000) / 1000) << " |";
    }
    md << "\n";
  };
  for (const SuiteResult& r : results) {
    row(r.condition, "best", r.best);
    best[r.condition] = MetricsJson(r.best);
    if (r.last) {
      row(r.condition, "last", *r.last);
      last[r.condition] = MetricsJson(*r.last);
    }
  }
  summary["suite"] = best;
  if (!last.is_null()) summary["suite_last"] = last;
  csv.Write((run_dir / "suite.csv").string());
  base::WriteFileAtomic(run_dir / "suite.md", md.str());
  base::WriteFileAtomic(run_dir / "summary.json", summary.dump(2) + "\n");
  spdlog::info("test suite ({} conditions) → {}\n{}", results.size(),
               (run_dir / "suite.md").string(), md.str());
}

}  // namespace app::lab
