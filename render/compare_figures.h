#pragma once
/// The figures that compare runs (docs/design.md §6): torques side by side, grouped bars over
/// seeds, tables and gaits (sweep_figures.h: across seeds). Each is written
/// in every render.format (the path's extension replaced by .png, .svg, .pdf), each file atomically
/// (a temporary name in the same folder, then rename). Labels from the caller are shown verbatim.

#include <array>
#include <string>
#include <vector>

#include "render/plot_style.h"
#include "render/run_records.h"

namespace render {

/// Two or more runs' torques stacked with one shared time axis, each run's panel titled with its
/// label and followed by its differences |τi| − |τj| (as the run's torque figure), all on one
/// torque scale and one difference scale, so the panels compare by eye (the paper's Figures 5 vs
/// 6). The motors' ± limits are drawn as in DrawTorque (NaN: not drawn).
/// @throws std::runtime_error when the counts differ, a run's eval.csv is bad, or on a write error.
void DrawTorqueComparison(const std::vector<std::string>& run_dirs,
                          const std::vector<std::string>& labels, const std::string& out_png,
                          const std::array<double, 3>& limit_nm = {kNaN, kNaN, kNaN},
                          const PlotStyle& style = {});

/// A grouped bar chart: for each group (x category) one bar per series, the mean over seeds with an
/// error bar of the 95 % interval of that mean (MeanWithInterval: Student's t, n − 1 degrees of
/// freedom; none for one seed), and every seed's value as a dot.
struct GroupedBars {
  std::string title;
  std::string x_label;
  std::string y_label;  ///< with its unit, e.g. "torque difference (N·m)"
  std::vector<std::string> groups;
  std::vector<std::string> series;
  /// values[group][series][seed]; NaN seeds are skipped, an empty list draws no bar.
  std::vector<std::vector<std::vector<double>>> values;
  /// false: each bar is one value, not seeds (a tuning study's importances): no dots, no interval,
  /// and the legend says neither.
  bool per_seed = true;
};
/// @throws std::invalid_argument when the shape of values does not match groups × series;
/// std::runtime_error on a write error.
void DrawGroupedBars(const GroupedBars& bars, const std::string& out_png,
                     const PlotStyle& style = {});

/// A table rendered as an image: a header row and rows of text. A column whose cells all parse as
/// numbers (a trailing unit or "± sd" allowed; "n/a", "-", "nan" count as missing) is right-aligned
/// with its header; other columns are left-aligned.
struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
/// @throws std::invalid_argument when a row is longer than the header; std::runtime_error on a
/// write error.
void DrawTable(const Table& table, const std::string& out_png, const PlotStyle& style = {});

/// Figure 2: one or more gait.csv files drawn in W with the ground and any ramp, without training.
/// @throws std::runtime_error naming a bad file; std::invalid_argument when the counts differ.
void DrawGaits(const std::vector<std::string>& gait_csvs, const std::vector<std::string>& labels,
               const std::string& out_png, const PlotStyle& style = {});

}  // namespace render
