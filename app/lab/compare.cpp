#include "app/lab/compare.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <iterator>
#include <random>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "app/lab/run_folder.h"
#include "app/lab/usage_error.h"
#include "app/schema/yaml_walk.h"
#include "base/files.h"
#include "render/compare_figures.h"
#include "render/csv.h"
#include "render/run_figures.h"
#include "render/sweep_figures.h"

namespace app::lab {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The scalar at a dotted key of a YAML document, as text; empty when absent.
std::string Lookup(const YAML::Node& root, const std::string& key) {
  YAML::Node node = YAML::Clone(root);
  std::stringstream parts(key);
  std::string part;
  while (std::getline(parts, part, '.')) {
    if (!node.IsMap() || !node[part]) return {};
    node = node[part];
  }
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

std::string FormatNumber(double v, int digits = 3) {
  if (std::isnan(v)) return "n/a";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(std::abs(v) >= 100 ? 0 : digits);
  s << v;
  return s.str();
}

/// Every scalar of `node` under its dotted key (lists and empty maps as flow-style YAML).
void FlattenConfig(const YAML::Node& node, const std::string& prefix,
                   std::map<std::string, std::string>* out) {
  if (node.IsMap() && node.size() > 0) {
    for (const auto& entry : node) {
      const std::string key = entry.first.as<std::string>();
      FlattenConfig(entry.second, prefix.empty() ? key : prefix + "." + key, out);
    }
    return;
  }
  if (node.IsScalar()) {
    (*out)[prefix] = node.Scalar();
    return;
  }
  YAML::Emitter text;
  text << YAML::Flow << node;
  (*out)[prefix] = text.c_str();
}

/// Keys that cannot change a run's numbers or differ between the runs of a group by design.
bool IgnoredInDifferences(const std::string& key) {
  for (const char* section : {"render.", "output."}) {
    if (key.rfind(section, 0) == 0) return true;
  }
  return key == "seed" || key == "name" || key == "description";
}

/// Each joint's torque limit from a config.yaml's motor section, N·m (NaN where absent).
std::array<double, 3> JointTorqueLimits(const YAML::Node& config) {
  std::array<double, 3> limit{kNaN, kNaN, kNaN};
  try {
    const YAML::Node motor = config["motor"];
    if (!motor || !motor["torque_limit_nm"]) return limit;
    const double limit_nm = motor["torque_limit_nm"].as<double>();
    const YAML::Node gear = motor["gear_ratio"];
    for (std::size_t j = 0; j < limit.size(); ++j)
      limit[j] =
          limit_nm *
          (gear && gear.IsSequence() && gear.size() == limit.size() ? gear[j].as<double>() : 1.0);
  } catch (const YAML::Exception&) {
    return {kNaN, kNaN, kNaN};  // not drawn: the table and the warning still name the keys
  }
  return limit;
}

/// The rows of the comparison: one per combination of the `by` keys, in order of appearance.
std::vector<std::string> Values(const std::vector<RunRecord>& runs, const std::string& key) {
  std::vector<std::string> values;
  for (const RunRecord& r : runs) {
    const std::string& v = r.keys.at(key);
    if (std::find(values.begin(), values.end(), v) == values.end()) values.push_back(v);
  }
  // Numbers sort numerically, so loads read 3, 4, 7 whatever the run order.
  std::stable_sort(values.begin(), values.end(), [](const std::string& a, const std::string& b) {
    char* ea = nullptr;
    char* eb = nullptr;
    const double da = std::strtod(a.c_str(), &ea);
    const double db = std::strtod(b.c_str(), &eb);
    if (*ea == '\0' && *eb == '\0' && !a.empty() && !b.empty()) return da < db;
    return false;
  });
  return values;
}

/// A metric's name for an axis, with its unit.
std::string MetricLabel(const std::string& metric) {
  static const std::map<std::string, std::string> kLabels = {
      {"tracking_rms_mm", "tracking error, rms (mm)"},
      {"tracking_max_mm", "tracking error, max (mm)"},
      {"completion_rate", "completion rate"},
      {"torque_diff_nm", "torque difference (N·m)"},
      {"cycles_to_converge", "attempts to converge"},
      {"train_wall_s", "training wall time (s)"},
      {"train_steps_per_s", "training speed (steps/s)"},
      {"steps_per_cycle", "control steps per cycle"},
      {"cycle_time_s", "cycle time (s)"},
  };
  const auto it = kLabels.find(metric);
  return it == kLabels.end() ? metric : it->second;
}

std::string GroupName(const RunRecord& r, const std::vector<std::string>& by) {
  std::string name;
  for (const std::string& k : by) name += (name.empty() ? "" : ", ") + k + "=" + r.keys.at(k);
  return name.empty() ? "all runs" : name;
}

/// The groups in order of their sorted key values.
std::vector<std::string> OrderedGroups(const std::vector<RunRecord>& runs,
                                       const CompareSpec& spec) {
  std::vector<RunRecord> sorted = runs;
  for (auto k = spec.by.rbegin(); k != spec.by.rend(); ++k) {
    const std::vector<std::string> order = Values(runs, *k);
    std::stable_sort(sorted.begin(), sorted.end(), [&](const RunRecord& a, const RunRecord& b) {
      return std::find(order.begin(), order.end(), a.keys.at(*k)) <
             std::find(order.begin(), order.end(), b.keys.at(*k));
    });
  }
  std::vector<std::string> groups;
  for (const RunRecord& r : sorted) {
    const std::string g = GroupName(r, spec.by);
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  return groups;
}

/// "300 (runs/a, runs/b), 100 (runs/c)": each value of a differing key and its runs.
std::string ValuesText(const KeyDifference& d) {
  constexpr std::size_t kRunsNamed = 3;  // per value; more are counted
  std::string text;
  for (std::size_t v = 0; v < d.values.size(); ++v) {
    const auto& [value, dirs] = d.values[v];
    text += (v > 0 ? ", " : "") + value + " (";
    for (std::size_t i = 0; i < dirs.size() && i < kRunsNamed; ++i)
      text += (i > 0 ? ", " : "") + dirs[i].string();
    if (dirs.size() > kRunsNamed)
      text += " and " + std::to_string(dirs.size() - kRunsNamed) + " more";
    text += ")";
  }
  return text;
}

std::string DifferenceHeadline(const std::vector<KeyDifference>& differences) {
  return "the compared runs differ in " + std::to_string(differences.size()) +
         (differences.size() == 1 ? " key" : " keys") +
         " besides the compared ones, so their difference is not the compared keys' alone";
}

/// The learning curves across seeds and the performance profile of completion, one condition per
/// group and `against` value (the runs of a condition are its seeds; against seed, per group).
void WriteSweepFigures(const std::vector<RunRecord>& runs, const CompareSpec& spec,
                       const std::vector<std::string>& groups,
                       const std::vector<std::string>& columns, const fs::path& out) {
  const bool by_seed = spec.against == "seed";
  std::vector<render::SweepCondition> curves;
  std::vector<render::ProfileSeries> profile;
  for (const std::string& g : groups) {
    for (const std::string& c : by_seed ? std::vector<std::string>{""} : columns) {
      const std::string label = c.empty() ? g : g + ", " + spec.against + "=" + c;
      render::SweepCondition condition{label, {}};
      render::ProfileSeries series{label, {}};
      for (const RunRecord& r : runs) {
        if (GroupName(r, spec.by) != g) continue;
        if (!c.empty() && r.keys.at(spec.against) != c) continue;
        series.completions.push_back(r.completion_rate);
        if (!fs::exists(r.dir / "train.csv")) continue;
        std::vector<render::TrainAttempt> log =
            render::ReadTrainCsv((r.dir / "train.csv").string());
        if (!log.empty()) condition.seeds.push_back(std::move(log));
      }
      if (!condition.seeds.empty()) curves.push_back(std::move(condition));
      profile.push_back(std::move(series));
    }
  }
  if (!curves.empty()) {
    render::DrawSweepLearningCurves(curves, render::RunFigureOptions{}.learning_window,
                                    (out / "learning_curves.png").string());
  }
  render::DrawPerformanceProfile(profile, (out / "performance_profile.png").string());
}

}  // namespace

Stats ComputeStats(const std::vector<double>& values) {
  Stats s;
  double sum = 0.0;
  for (double v : values) {
    if (std::isnan(v)) continue;
    sum += v;
    ++s.n;
  }
  if (s.n == 0) return {kNaN, kNaN, 0};
  s.mean = sum / s.n;
  double ss = 0.0;
  for (double v : values) {
    if (!std::isnan(v)) ss += (v - s.mean) * (v - s.mean);
  }
  s.sd = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  return s;
}

double RelativeChangePercent(double a, double b) {
  if (std::isnan(a) || std::isnan(b) || a == 0.0) return kNaN;
  return 100.0 * (b - a) / a;
}

double InterquartileMean(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const std::size_t cut = values.size() / 4;
  double sum = 0.0;
  for (std::size_t i = cut; i < values.size() - cut; ++i) sum += values[i];
  return sum / static_cast<double>(values.size() - 2 * cut);
}

double OptimalityGap(const std::vector<double>& values, double target) {
  double sum = 0.0;
  int n = 0;
  for (const double v : values) {
    if (std::isnan(v)) continue;
    sum += std::max(0.0, target - v);
    ++n;
  }
  return n > 0 ? sum / n : kNaN;
}

Interval IqmBootstrapInterval(const std::vector<std::vector<double>>& strata, int resamples,
                              std::uint64_t seed) {
  std::vector<std::vector<double>> clean;
  for (const std::vector<double>& stratum : strata) {
    std::vector<double> c;
    std::copy_if(stratum.begin(), stratum.end(), std::back_inserter(c),
                 [](double v) { return !std::isnan(v); });
    if (!c.empty()) clean.push_back(std::move(c));
  }
  if (clean.empty() || resamples < 1) return {kNaN, kNaN};
  std::mt19937_64 rng(seed);
  std::vector<double> iqms, pooled;
  for (int r = 0; r < resamples; ++r) {
    pooled.clear();
    for (const std::vector<double>& stratum : clean) {
      std::uniform_int_distribution<std::size_t> pick(0, stratum.size() - 1);
      for (std::size_t i = 0; i < stratum.size(); ++i) pooled.push_back(stratum[pick(rng)]);
    }
    iqms.push_back(InterquartileMean(pooled));
  }
  std::sort(iqms.begin(), iqms.end());
  const auto at = [&](double index) {
    return iqms[std::clamp<std::size_t>(static_cast<std::size_t>(index), 0, iqms.size() - 1)];
  };
  return {at(std::floor(0.025 * resamples)), at(std::ceil(0.975 * resamples) - 1)};
}

std::vector<fs::path> FindRuns(const std::vector<fs::path>& dirs) {
  std::vector<fs::path> runs;
  for (const fs::path& d : dirs) {
    if (fs::exists(d / "summary.json")) {
      runs.push_back(d);
      continue;
    }
    std::vector<fs::path> below;
    for (const auto& entry : fs::directory_iterator(d)) {
      if (entry.is_directory() && fs::exists(entry.path() / "summary.json"))
        below.push_back(entry.path());
    }
    std::sort(below.begin(), below.end());
    runs.insert(runs.end(), below.begin(), below.end());
  }
  return runs;
}

std::vector<RunRecord> ReadRuns(const std::vector<fs::path>& runs, const CompareSpec& spec) {
  std::vector<RunRecord> records;
  std::vector<std::string> keys = spec.by;
  if (!spec.against.empty()) keys.push_back(spec.against);
  for (const fs::path& dir : runs) {
    RunRecord r;
    r.dir = dir;
    const fs::path summary_path = dir / "summary.json";
    const nlohmann::json summary = ReadRunJson(summary_path);
    for (const std::string& m : spec.metrics) {
      // A dotted name reaches into summary.json's objects: suite.heavier.tracking_rms_mm.
      std::string pointer = "/" + m;
      std::replace(pointer.begin(), pointer.end(), '.', '/');
      const nlohmann::json::json_pointer path(pointer);
      if (!summary.contains(path)) {
        throw UsageError(summary_path.string() + ": no metric '" + m +
                         "' (see docs/design.md §5 for the metrics)");
      }
      const nlohmann::json& v = summary[path];
      if (!v.is_null() && !v.is_number()) {
        throw UsageError(summary_path.string() + ": metric '" + m + "' is not a number");
      }
      r.metrics[m] = v.is_null() ? kNaN : v.get<double>();
    }
    const auto completion = summary.find("completion_rate");
    r.completion_rate =
        completion != summary.end() && completion->is_number() ? completion->get<double>() : kNaN;
    const fs::path config_path = dir / "config.yaml";
    const std::string text =
        base::ReadFileBounded(config_path, kMaxRunFileBytes, "run's config.yaml");
    if (const std::string reason = schema::UnwalkableYaml(text); !reason.empty()) {
      throw UsageError(config_path.string() + ": " + reason);
    }
    const YAML::Node config = YAML::Load(text);
    FlattenConfig(config, "", &r.config);
    r.joint_torque_limit_nm = JointTorqueLimits(config);
    for (const std::string& k : keys) {
      r.keys[k] = Lookup(config, k);
      if (r.keys[k].empty()) {
        throw UsageError(config_path.string() + ": no key '" + k + "' to compare by");
      }
    }
    records.push_back(std::move(r));
  }
  return records;
}

std::vector<KeyDifference> DifferingKeys(const std::vector<RunRecord>& runs,
                                         const CompareSpec& spec) {
  std::set<std::string> compared(spec.by.begin(), spec.by.end());
  if (!spec.against.empty()) compared.insert(spec.against);
  std::set<std::string> all;
  for (const RunRecord& r : runs) {
    for (const auto& [key, value] : r.config) all.insert(key);
  }
  std::vector<KeyDifference> differences;
  for (const std::string& key : all) {
    if (compared.count(key) != 0 || IgnoredInDifferences(key)) continue;
    // A compared key's sub-keys (by: eval.suite) are compared too.
    if (std::any_of(compared.begin(), compared.end(),
                    [&](const std::string& c) { return key.rfind(c + ".", 0) == 0; }))
      continue;
    KeyDifference d{key, {}};
    for (const RunRecord& r : runs) {
      const auto it = r.config.find(key);
      if (it == r.config.end()) continue;
      auto v = std::find_if(d.values.begin(), d.values.end(),
                            [&](const auto& entry) { return entry.first == it->second; });
      if (v == d.values.end()) v = d.values.insert(d.values.end(), {it->second, {}});
      v->second.push_back(r.dir);
    }
    if (d.values.size() > 1) differences.push_back(std::move(d));
  }
  return differences;
}

std::string DifferenceWarning(const std::vector<KeyDifference>& differences) {
  if (differences.empty()) return {};
  std::string text = DifferenceHeadline(differences) + ":\n";
  for (const KeyDifference& d : differences) text += "  " + d.key + ": " + ValuesText(d) + "\n";
  return text;
}

std::string MeanIntervalCell(const std::vector<double>& values) {
  const render::MeanInterval m = render::MeanWithInterval(values);
  if (m.n == 0) return "n/a";
  if (m.n == 1) return FormatNumber(m.mean) + " (1)";
  return FormatNumber(m.mean) + " ± " + FormatNumber(m.hi - m.mean) + " (" + std::to_string(m.n) +
         ")";
}

void WriteTails(const std::vector<RunRecord>& runs, const CompareSpec& spec, const fs::path& out) {
  constexpr double kTarget = 0.95;  // issue 23's bar for every condition
  constexpr int kResamples = 10000;
  constexpr std::uint64_t kBootstrapSeed = 23;
  const std::string suffix = ".completion_rate";
  std::vector<std::string> metrics;
  for (const std::string& m : spec.metrics) {
    if (m == "completion_rate" || (m.size() > suffix.size() &&
                                   m.compare(m.size() - suffix.size(), suffix.size(), suffix) == 0))
      metrics.push_back(m);
  }
  if (metrics.empty() || runs.empty()) return;
  const std::vector<std::string> columns =
      spec.against.empty() ? std::vector<std::string>{""} : Values(runs, spec.against);
  render::CsvWriter csv({"group", "against", "metric", "n", "worst", "mean", "iqm", "iqm_ci95_lo",
                         "iqm_ci95_hi", "gap_to_0.95"});
  std::ostringstream md;
  md << "# Tails of completion\n\n"
     << "Per group, each run (by seed) and per completion metric: the **worst** run, the mean, the "
        "IQM (mean of the middle half of the runs) with its 95 % stratified-bootstrap interval ("
     << kResamples
     << " resamples of the runs; per metric one stratum, over the metrics pooled one stratum "
        "each), and the optimality gap to "
     << FormatNumber(kTarget, 2)
     << " (the mean shortfall below it). The worst run is the figure: the IQM hides tails.\n";
  const auto row_of = [](const std::string& label, const std::vector<std::string>& cells) {
    std::string line = "| " + label + " |";
    for (const std::string& c : cells) line += " " + c + " |";
    return line + "\n";
  };
  for (const std::string& g : OrderedGroups(runs, spec)) {
    for (const std::string& c : columns) {
      std::vector<const RunRecord*> members;
      for (const RunRecord& r : runs) {
        if (GroupName(r, spec.by) == g && (c.empty() || r.keys.at(spec.against) == c))
          members.push_back(&r);
      }
      if (members.empty()) continue;
      md << "\n## " << g << (c.empty() ? "" : ", " + spec.against + "=" + c) << "\n\n";
      std::vector<std::string> names;
      for (const std::string& m : metrics)
        names.push_back(m == "completion_rate" ? m : m.substr(0, m.size() - suffix.size()));
      std::string rule = "|---|";
      for (std::size_t i = 0; i < metrics.size(); ++i) rule += "---:|";
      md << row_of("seed", names) << rule << "\n";
      std::vector<std::vector<double>> values(metrics.size());
      for (const RunRecord* r : members) {
        std::vector<std::string> cells;
        for (std::size_t i = 0; i < metrics.size(); ++i) {
          values[i].push_back(r->metrics.at(metrics[i]));
          cells.push_back(FormatNumber(values[i].back()));
        }
        const auto seed = r->config.find("seed");
        md << row_of(seed == r->config.end() ? r->dir.filename().string() : seed->second, cells);
      }
      auto add = [&](const std::string& metric, const std::vector<std::vector<double>>& strata,
                     std::vector<std::string>* worst, std::vector<std::string>* mean,
                     std::vector<std::string>* iqm, std::vector<std::string>* gap) {
        std::vector<double> all;
        for (const auto& s : strata) all.insert(all.end(), s.begin(), s.end());
        std::vector<double> finite;
        std::copy_if(all.begin(), all.end(), std::back_inserter(finite),
                     [](double v) { return !std::isnan(v); });
        const double w = finite.empty() ? kNaN : *std::min_element(finite.begin(), finite.end());
        const Stats st = ComputeStats(all);
        const double q = InterquartileMean(all);
        const Interval ci = IqmBootstrapInterval(strata, kResamples, kBootstrapSeed);
        const double gp = OptimalityGap(all, kTarget);
        csv.Row().Add(g).Add(c).Add(metric).Add(st.n).Add(w).Add(st.mean).Add(q);
        csv.Add(ci.lo).Add(ci.hi).Add(gp);
        worst->push_back("**" + FormatNumber(w) + "**");
        mean->push_back(FormatNumber(st.mean));
        iqm->push_back(FormatNumber(q) + " [" + FormatNumber(ci.lo) + ", " + FormatNumber(ci.hi) +
                       "]");
        gap->push_back(FormatNumber(gp));
      };
      std::vector<std::string> worst, mean, iqm, gap;
      for (std::size_t i = 0; i < metrics.size(); ++i)
        add(metrics[i], {values[i]}, &worst, &mean, &iqm, &gap);
      md << row_of("**worst**", worst) << row_of("mean", mean) << row_of("IQM [95 % CI]", iqm)
         << row_of("gap to " + FormatNumber(kTarget, 2), gap);
      if (metrics.size() > 1) {
        std::vector<std::string> w, mn, q, gp;
        add("all", values, &w, &mn, &q, &gp);
        md << "\nAll " << metrics.size() << " metrics pooled (" << members.size() * metrics.size()
           << " run × metric values, stratified by metric): worst " << w[0] << ", mean " << mn[0]
           << ", IQM " << q[0] << ", gap " << gp[0] << ".\n";
      }
    }
  }
  csv.Write((out / "tails.csv").string());
  base::WriteFileAtomic(out / "tails.md", md.str());
  std::cout << "\n" << md.str();
}

void WriteComparison(const std::vector<RunRecord>& runs, const CompareSpec& spec,
                     const fs::path& out, bool no_figures) {
  if (runs.empty())
    throw UsageError("compare: no run folders (folders holding summary.json) found");
  fs::create_directories(out);
  const std::vector<KeyDifference> differences = DifferingKeys(runs, spec);
  const std::string warning = DifferenceWarning(differences);
  if (!warning.empty()) std::cerr << "warning: " << warning << std::flush;
  const std::vector<std::string> columns =
      spec.against.empty() ? std::vector<std::string>{""} : Values(runs, spec.against);

  const std::vector<std::string> groups = OrderedGroups(runs, spec);
  auto values_of = [&](const std::string& group, const std::string& column,
                       const std::string& metric) {
    std::vector<double> v;
    for (const RunRecord& r : runs) {
      if (GroupName(r, spec.by) != group) continue;
      if (!spec.against.empty() && r.keys.at(spec.against) != column) continue;
      v.push_back(r.metrics.at(metric));
    }
    return v;
  };

  // table.csv: one row per group × column × metric (long form, easy to re-plot).
  render::CsvWriter csv(
      {"group", "against", "metric", "mean", "sd", "n", "ci95_lo", "ci95_hi", "change_pct"});
  // table.md / table.png: one row per group × metric, a column per `against` value and the change.
  render::Table table;
  // Without `against` the value column's header names the interval; with it, the title does.
  table.title = "gaitlab comparison" +
                (spec.against.empty() ? "" : " against " + spec.against + ": mean ± 95 % CI (n)");
  table.header = {"group", "metric"};
  for (const std::string& c : columns)
    table.header.push_back(c.empty() ? "mean ± 95 % CI (n)" : spec.against + "=" + c);
  const bool with_change = columns.size() >= 2;
  for (std::size_t c = 1; with_change && c < columns.size(); ++c) {
    table.header.push_back("change " + columns[c] + " vs " + columns[0] + " (%)");
  }
  for (const std::string& g : groups) {
    for (const std::string& m : spec.metrics) {
      std::vector<std::string> row{g, m};
      std::vector<Stats> stats;
      std::vector<render::MeanInterval> intervals;
      for (const std::string& c : columns) {
        const std::vector<double> values = values_of(g, c, m);
        stats.push_back(ComputeStats(values));
        intervals.push_back(render::MeanWithInterval(values));
        row.push_back(MeanIntervalCell(values));
      }
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const double change = c > 0 ? RelativeChangePercent(stats[0].mean, stats[c].mean) : kNaN;
        csv.Row()
            .Add(g)
            .Add(columns[c])
            .Add(m)
            .Add(stats[c].mean)
            .Add(stats[c].sd)
            .Add(stats[c].n)
            .Add(intervals[c].lo)
            .Add(intervals[c].hi)
            .Add(change);
        if (c > 0) row.push_back(FormatNumber(change, 1));
      }
      table.rows.push_back(row);
    }
  }
  csv.Write((out / "table.csv").string());

  std::ostringstream md;
  md << "# " << table.title << "\n\n";
  if (!differences.empty()) {
    md << "**Warning:** " << DifferenceHeadline(differences) << ":\n\n";
    for (const KeyDifference& d : differences)
      md << "- `" << d.key << "`: " << ValuesText(d) << "\n";
    md << "\n";
  }
  md << "Each cell: the mean over the runs of the group ± the half-width of the 95 % confidence "
        "interval of that mean (Student's t with n − 1 degrees of freedom), and the number of "
        "runs n. One run has no interval: its value stands alone. Bars in the figures show the "
        "same interval.";
  if (with_change)
    md << " Change: (value − " << spec.against << "=" << columns[0] << ") / that, in %.";
  md << "\n\n|";
  for (const std::string& h : table.header) md << " " << h << " |";
  md << "\n|";
  for (std::size_t i = 0; i < table.header.size(); ++i) md << (i < 2 ? "---|" : "---:|");
  md << "\n";
  for (const auto& row : table.rows) {
    md << "|";
    for (const std::string& cell : row) md << " " << cell << " |";
    md << "\n";
  }
  md << "\nRuns:\n\n";
  for (const RunRecord& r : runs) md << "- `" << r.dir.string() << "`\n";
  base::WriteFileAtomic(out / "table.md", md.str());
  render::DrawTable(table, (out / "table.png").string());
  std::cout << md.str();
  WriteTails(runs, spec, out);
  if (no_figures) return;

  // Bars of the first metric that is not completion (the torque difference in the paper's table).
  for (const std::string& m : spec.metrics) {
    render::GroupedBars bars;
    bars.title = MetricLabel(m) + " by " + (spec.by.empty() ? std::string("run") : spec.by.front());
    bars.x_label = spec.by.empty() ? "" : spec.by.front();
    bars.y_label = MetricLabel(m);
    // One grouping key: its name is the axis title, its values label the groups.
    for (const std::string& g : groups) {
      bars.groups.push_back(spec.by.size() == 1 ? g.substr(spec.by.front().size() + 1) : g);
    }
    for (const std::string& c : columns)
      bars.series.push_back(c.empty() ? m : spec.against + "=" + c);
    for (const std::string& g : groups) {
      std::vector<std::vector<double>> per_series;
      for (const std::string& c : columns) per_series.push_back(values_of(g, c, m));
      bars.values.push_back(per_series);
    }
    render::DrawGroupedBars(bars, (out / ("bars_" + m + ".png")).string());
  }

  // The paper's Figures 5 vs 6: one representative run (the first) per `against` value, stacked.
  if (with_change) {
    std::vector<std::string> dirs;
    std::vector<std::string> labels;
    for (const std::string& c : columns) {
      for (const RunRecord& r : runs) {
        if (r.keys.at(spec.against) == c && fs::exists(r.dir / "eval.csv")) {
          dirs.push_back(r.dir.string());
          // A sweep's folder name holds the compared value already.
          const std::string value = spec.against + "=" + c, folder = r.dir.filename().string();
          labels.push_back(folder.find(value) != std::string::npos ? folder
                                                                   : value + "  (" + folder + ")");
          break;
        }
      }
    }
    if (dirs.size() == columns.size()) {
      // The limits are drawn when every run has the same ones (else the warning names them).
      std::array<double, 3> limit_nm = runs.front().joint_torque_limit_nm;
      for (const RunRecord& r : runs) {
        if (r.joint_torque_limit_nm != limit_nm) limit_nm = {kNaN, kNaN, kNaN};
      }
      render::DrawTorqueComparison(dirs, labels, (out / "torque_comparison.png").string(),
                                   limit_nm);
    }
  }
  WriteSweepFigures(runs, spec, groups, columns, out);
  // Figure 2: the gaits of the runs (one per group), when they logged them.
  std::vector<std::string> gaits;
  std::vector<std::string> gait_labels;
  for (const std::string& g : groups) {
    for (const RunRecord& r : runs) {
      if (GroupName(r, spec.by) == g && fs::exists(r.dir / "gait.csv")) {
        gaits.push_back((r.dir / "gait.csv").string());
        gait_labels.push_back(g);
        break;
      }
    }
  }
  if (!gaits.empty()) render::DrawGaits(gaits, gait_labels, (out / "gaits.png").string());
  spdlog::info("comparison of {} runs in {}", runs.size(), out.string());
}

}  // namespace app::lab
