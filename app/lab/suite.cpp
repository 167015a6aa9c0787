#include "app/lab/suite.h"

#include <cmath>
#include <map>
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
constexpr double kPercent = 100.0;
constexpr double kMsPerS = 1000.0;

// The metrics a suite reports, with their summary.json names.
const std::vector<std::string> kMetrics = {"completion_rate", "tracking_rms_mm", "tracking_max_mm",
                                           "torque_diff_nm", "torque_ripple_nm"};

std::vector<double> MetricValues(const EvalMetrics& m) {
  return {m.completion_rate, m.tracking_rms_mm, m.tracking_max_mm, m.torque_diff_nm,
          m.torque_ripple_nm};
}

nlohmann::json MetricsJson(const EvalMetrics& m, const SuitePassConfig& pass) {
  nlohmann::json j;
  const std::vector<double> values = MetricValues(m);
  for (std::size_t k = 0; k < kMetrics.size(); ++k) j[kMetrics[k]] = values[k];
  j["pass"] = SuitePasses(m, pass);
  return j;
}

/// 9 significant digits, as the CSV files write numbers: 1.3 × 3 kg reads 3.9, not
/// 3.9000000000000004, in the overrides and in the words.
std::string Number(double x) {
  return fmt::format("{:.9g}", x);
}

/// A condition of the experiment file in words: each override as its key's doc, value and unit.
std::string DefineByKeys(const std::vector<schema::Assignment>& overrides) {
  if (overrides.empty()) return "the experiment as it is";
  std::map<std::string, schema::KeyInfo> keys;
  for (const schema::KeyInfo& k : ExperimentSchema().Keys()) keys.emplace(k.key, k);
  std::string words;
  for (const schema::Assignment& a : overrides) {
    const schema::KeyInfo& k = keys.at(a.key);  // checked when the suite was loaded
    const bool unit = !k.unit.empty() && k.unit != "1";
    words += (words.empty() ? "" : "; ") + k.doc + ": " + a.value + (unit ? " " + k.unit : "");
  }
  return words;
}

std::string Overrides(const std::vector<schema::Assignment>& overrides) {
  if (overrides.empty()) return "none";
  std::string text;
  for (const schema::Assignment& a : overrides)
    text += (text.empty() ? "" : ", ") + ("`" + a.key + "=" + a.value + "`");
  return text;
}

}  // namespace

std::vector<SuiteCondition> SuiteConditions(
    const schema::Experiment<ExperimentConfig>& experiment) {
  if (!experiment.suite.empty()) {
    std::vector<SuiteCondition> conditions;
    for (const schema::SweepVariant& v : experiment.suite)
      conditions.push_back({v.name, DefineByKeys(v.assignments), v.assignments});
    return conditions;
  }
  const ExperimentConfig& c = experiment.config;
  const double model_kg = c.load.Modelled().mass_kg;
  const double heavier_kg = (1 + kPayloadError) * model_kg;
  const double lighter_kg = (1 - kPayloadError) * model_kg;
  const double latency_s = c.motor.latency_s + kExtraLatencyPeriods * c.sim.control_period_s;
  const std::string percent = Number(kPayloadError * kPercent) + " %";
  return {
      {"nominal", "the experiment as trained and evaluated", {}},
      {"heavier",
       "payload " + percent + " heavier than the controllers' model (" + Number(heavier_kg) +
           " kg against " + Number(model_kg) + " kg)",
       {{"load.mass_kg", Number(heavier_kg)}, {"load.model_mass_kg", Number(model_kg)}}},
      {"lighter",
       "payload " + percent + " lighter than the controllers' model (" + Number(lighter_kg) +
           " kg against " + Number(model_kg) + " kg)",
       {{"load.mass_kg", Number(lighter_kg)}, {"load.model_mass_kg", Number(model_kg)}}},
      {"latency",
       "command latency " + std::to_string(kExtraLatencyPeriods) + " control periods longer (" +
           Number(latency_s * kMsPerS) + " ms against " + Number(c.motor.latency_s * kMsPerS) +
           " ms)",
       {{"motor.latency_s", Number(latency_s)}}},
      {"noise",
       "sensor noise a real rig shows: " + Number(kAngleNoise_rad) + " rad on the angles, " +
           Number(kVelocityNoise_rad_s) + " rad/s on the speeds (standard deviations)",
       {{"sensor.angle_noise_rad", Number(kAngleNoise_rad)},
        {"sensor.velocity_noise_rad_s", Number(kVelocityNoise_rad_s)}}},
      {"ramp", "the ramp obstacle on, drawn per episode from ramp.*", {{"ramp.enabled", "true"}}},
  };
}

std::vector<ResolvedSuiteCondition> ResolveSuite(
    const schema::Experiment<ExperimentConfig>& experiment) {
  std::vector<ResolvedSuiteCondition> resolved;
  for (const SuiteCondition& condition : SuiteConditions(experiment)) {
    ResolvedSuiteCondition c{condition, experiment.config};
    ExperimentSchema().ApplyAssignments(c.config, condition.overrides,
                                        "eval.suite." + condition.name);
    resolved.push_back(std::move(c));
  }
  return resolved;
}

std::vector<SuiteResult> RunSuite(const schema::Experiment<ExperimentConfig>& experiment,
                                  const fs::path& run_dir) {
  const std::vector<ResolvedSuiteCondition> conditions = ResolveSuite(experiment);
  const bool has_last = fs::exists(run_dir / "last.ckpt");
  std::vector<SuiteResult> results;
  for (std::size_t i = 0; i < conditions.size(); ++i) {
    const ExperimentConfig& config = conditions[i].config;
    SuiteResult r{
        conditions[i].condition, SuiteSeed(experiment.config, static_cast<int>(i)), {}, {}};
    const int cycles = experiment.config.eval.suite_cycles;
    const int chain = experiment.config.eval.suite_chain_cycles;
    r.best = EvaluateFresh(config, LoadController(config, run_dir).step, cycles, chain, r.seed);
    if (has_last && config.controller == "dqn") {
      const LoadedController last = LoadController(config, run_dir, "last.ckpt");
      r.last = EvaluateFresh(config, last.step, cycles, chain, r.seed);
    }
    results.push_back(std::move(r));
  }
  return results;
}

bool SuitePasses(const EvalMetrics& m, const SuitePassConfig& pass) {
  return m.completion_rate >= pass.min_completion_rate &&
         m.tracking_rms_mm <= pass.max_tracking_rms_mm;
}

std::string SuiteMarkdown(const std::vector<SuiteResult>& results, const ExperimentConfig& config) {
  const SuitePassConfig& pass = config.eval.suite_pass;
  std::ostringstream md;
  md << "# Test suite\n\n"
     << "Each condition evaluates the policy greedily for `eval.suite_cycles` cycles (chained "
        "while they complete"
     << (config.eval.suite_chain_cycles > 0
             ? ", at most " + std::to_string(config.eval.suite_chain_cycles) +
                   " in a row (`eval.suite_chain_cycles`)"
             : std::string())
     << ") on episodes of its own seed (SuiteSeed of the experiment's seed " << config.seed
     << "). Policy `best` is policy.ckpt (the best validation), `last` is "
     << "last.ckpt. A row passes when `completion_rate` ≥ " << Number(pass.min_completion_rate)
     << " and `tracking_rms_mm` ≤ " << Number(pass.max_tracking_rms_mm)
     << " mm (`eval.suite_pass`).\n\n";
  md << "| condition | policy | cycles | seed |";
  for (const std::string& m : kMetrics) md << " " << m << " |";
  md << " pass |\n|---|---|---:|---:|";
  for (std::size_t k = 0; k < kMetrics.size(); ++k) md << "---:|";
  md << "---|\n";
  int passed = 0, rows = 0;
  auto row = [&](const SuiteResult& r, const char* policy, const EvalMetrics& m) {
    md << "| " << r.condition.name << " | " << policy << " | " << m.cycles << " | " << r.seed
       << " |";
    for (const double v : MetricValues(m)) md << " " << Number(std::round(v * 1000) / 1000) << " |";
    const bool ok = SuitePasses(m, pass);
    md << " " << (ok ? "pass" : "FAIL") << " |\n";
    passed += ok ? 1 : 0;
    ++rows;
  };
  for (const SuiteResult& r : results) {
    row(r, "best", r.best);
    if (r.last) row(r, "last", *r.last);
  }
  md << "\n"
     << passed << " of " << rows << " rows pass.\n\n## Conditions\n\n"
     << "| condition | definition | overrides |\n|---|---|---|\n";
  for (const SuiteResult& r : results) {
    md << "| " << r.condition.name << " | " << r.condition.definition << " | "
       << Overrides(r.condition.overrides) << " |\n";
  }
  return md.str();
}

void WriteSuite(const std::vector<SuiteResult>& results, const ExperimentConfig& config,
                const fs::path& run_dir) {
  const SuitePassConfig& pass = config.eval.suite_pass;
  std::vector<std::string> header = {"condition", "policy", "cycles", "seed"};
  header.insert(header.end(), kMetrics.begin(), kMetrics.end());
  header.push_back("pass");
  render::CsvWriter csv(header);
  nlohmann::json summary = ReadRunJson(run_dir / "summary.json");
  nlohmann::json best, last;
  auto row = [&](const SuiteResult& r, const char* policy, const EvalMetrics& m) {
    csv.Row().Add(r.condition.name).Add(policy).Add(m.cycles).Add(std::to_string(r.seed));
    for (const double v : MetricValues(m)) csv.Add(v);
    csv.Add(SuitePasses(m, pass) ? 1 : 0);
  };
  for (const SuiteResult& r : results) {
    row(r, "best", r.best);
    best[r.condition.name] = MetricsJson(r.best, pass);
    if (r.last) {
      row(r, "last", *r.last);
      last[r.condition.name] = MetricsJson(*r.last, pass);
    }
  }
  summary["suite"] = best;
  if (!last.is_null()) summary["suite_last"] = last;
  const std::string md = SuiteMarkdown(results, config);
  csv.Write((run_dir / "suite.csv").string());
  base::WriteFileAtomic(run_dir / "suite.md", md);
  base::WriteFileAtomic(run_dir / "summary.json", summary.dump(2) + "\n");
  spdlog::info("test suite ({} conditions) → {}\n{}", results.size(),
               (run_dir / "suite.md").string(), md);
}

}  // namespace app::lab
