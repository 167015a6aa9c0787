#include "app/lab/compare.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "app/lab/run_folder.h"
#include "app/lab/usage_error.h"
#include "base/files.h"
#include "render/compare_figures.h"
#include "render/csv.h"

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

std::string MeanSd(const Stats& s) {
  if (s.n == 0) return "n/a";
  return FormatNumber(s.mean) + " ± " + FormatNumber(s.sd) + " (" + std::to_string(s.n) + ")";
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
      {"torque_diff_nm", "torque difference (N m)"},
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
    nlohmann::json summary;
    try {
      summary =
          nlohmann::json::parse(base::ReadFileBounded(summary_path, kMaxRunFileBytes, "summary"));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(summary_path.string() + ": not valid JSON: " + e.what());
    }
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
    const fs::path config_path = dir / "config.yaml";
    YAML::Node config;
    try {
      config = YAML::LoadFile(config_path.string());
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(config_path.string() + ": " + e.what());
    }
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

void WriteComparison(const std::vector<RunRecord>& runs, const CompareSpec& spec,
                     const fs::path& out, bool no_figures) {
  if (runs.empty())
    throw UsageError("compare: no run folders (folders holding summary.json) found");
  fs::create_directories(out);
  const std::vector<std::string> columns =
      spec.against.empty() ? std::vector<std::string>{""} : Values(runs, spec.against);

  // Groups in order of their sorted key values.
  std::vector<std::string> groups;
  {
    std::vector<RunRecord> sorted = runs;
    for (auto k = spec.by.rbegin(); k != spec.by.rend(); ++k) {
      const std::vector<std::string> order = Values(runs, *k);
      std::stable_sort(sorted.begin(), sorted.end(), [&](const RunRecord& a, const RunRecord& b) {
        return std::find(order.begin(), order.end(), a.keys.at(*k)) <
               std::find(order.begin(), order.end(), b.keys.at(*k));
      });
    }
    for (const RunRecord& r : sorted) {
      const std::string g = GroupName(r, spec.by);
      if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
    }
  }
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
  render::CsvWriter csv({"group", "against", "metric", "mean", "sd", "n", "change_pct"});
  // table.md / table.png: one row per group × metric, a column per `against` value and the change.
  render::Table table;
  table.title = "gaitlab comparison" + (spec.against.empty() ? "" : " against " + spec.against);
  table.header = {"group", "metric"};
  for (const std::string& c : columns)
    table.header.push_back(c.empty() ? "mean ± sd (n)" : spec.against + "=" + c);
  const bool with_change = columns.size() >= 2;
  for (std::size_t c = 1; with_change && c < columns.size(); ++c) {
    table.header.push_back("change " + columns[c] + " vs " + columns[0] + " (%)");
  }
  for (const std::string& g : groups) {
    for (const std::string& m : spec.metrics) {
      std::vector<std::string> row{g, m};
      std::vector<Stats> stats;
      for (const std::string& c : columns) {
        stats.push_back(ComputeStats(values_of(g, c, m)));
        row.push_back(MeanSd(stats.back()));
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
            .Add(change);
        if (c > 0) row.push_back(FormatNumber(change, 1));
      }
      table.rows.push_back(row);
    }
  }
  csv.Write((out / "table.csv").string());

  std::ostringstream md;
  md << "# " << table.title << "\n\n";
  md << "Mean ± sample standard deviation (number of runs) over the runs of each group.";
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
          labels.push_back(spec.against + "=" + c + "  (" + r.dir.filename().string() + ")");
          break;
        }
      }
    }
    if (dirs.size() == columns.size()) {
      render::DrawTorqueComparison(dirs, labels, (out / "torque_comparison.png").string());
    }
  }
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
