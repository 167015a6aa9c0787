#pragma once
/// Internal to render: pieces shared by the figure files (terrain, cycles, unit conversion).

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "render/canvas.h"
#include "render/run_records.h"

namespace render::detail {

/// Geometric plots are drawn in millimetres: the gait's features are a few centimetres.
inline constexpr double kMmPerM = 1000.0;

/// [begin, end) index ranges of consecutive steps with the same cycle number.
std::vector<std::pair<size_t, size_t>> CycleRanges(const std::vector<EvalStep>& eval);
/// [begin, end) index ranges of consecutive gait points with the same cycle number.
std::vector<std::pair<size_t, size_t>> CycleRanges(const std::vector<GaitPoint>& gait);

/// The ramps present in the records, each once (same shape and place within a micrometre).
std::vector<RampShape> DistinctRamps(const std::vector<RampShape>& ramps);

/// Adds a ramp's corners (shifted by x_shift_m, in mm) to a panel's bounds.
void IncludeRamp(Panel& panel, const RampShape& ramp, double x_shift_m);
/// Draws a ramp (shifted by x_shift_m) as a filled, outlined trapezoid, mm axes.
void DrawRamp(Panel& panel, const RampShape& ramp, double x_shift_m, const PlotStyle& style);

/// The ramp colour fill: the terrain colour faded toward the background.
Rgb RampFill(const PlotStyle& style);

/// Creates the folder a file goes into when it is missing.
/// @throws std::runtime_error naming the folder.
void EnsureParentFolder(const std::string& path);

/// Draws a figure title and a legend spanning the figure under it; returns the y (pt) where the
/// panels may start.
double DrawHeader(Figure& fig, const std::string& title, const std::vector<LegendEntry>& legend);

/// The height DrawHeader takes on a page width_pt wide.
double HeaderHeight(const PlotStyle& style, const std::string& title,
                    const std::vector<LegendEntry>& legend, double width_pt);

/// A figure one column wide holding one panel, `rows` panel heights tall, under its title and
/// legend (drawn): the panel is left to fill.
struct HeadedPanelFigure {
  HeadedPanelFigure(const PlotStyle& style, const std::string& title,
                    const std::vector<LegendEntry>& legend, double rows);
  double header;  ///< pt, the title's and legend's height (first: the members below use it)
  Figure fig;
  Panel panel;
};

/// The height a panel's x tick labels and axis title take under its plot: a panel that shows them
/// is this much taller than its neighbours, so that all their plots are alike.
double XAxisTextHeight(const PlotStyle& style);

/// Stance and swing spans ([t0, t1) in s, stance?) of an evaluation, from its phase column.
std::vector<std::pair<std::pair<double, double>, bool>> PhaseSpans(
    const std::vector<EvalStep>& eval);
/// Shades a laid-out time panel's stance and swing spans.
void DrawPhaseSpans(Panel& panel, const std::vector<EvalStep>& eval, const PlotStyle& style);
/// Where a time axis starts: at 0 when the data starts within a few percent of the span after 0.
double TimeAxisStart(double t0, double t_end);

/// An axis fitted to values: their finite range with a small margin each side (0 included when
/// include_zero); a unit range when there is none.
std::pair<double, double> FittedRange(const std::vector<double>& values, bool include_zero);

/// The moving mean of the last `window` values (fewer at the start), NaN values skipped; NaN
/// where the window holds none.
std::vector<double> MovingMean(const std::vector<double>& values, int window);
/// Whether any value is finite.
bool AnyFinite(const std::vector<double>& values);

/// The motor pairs whose torque difference the reward's torque term acts on (docs/design.md §5),
/// in summary.json's order: J1J2, J2J3, J1J3 (motor indices 0–2).
inline constexpr std::array<std::pair<int, int>, 3> kTorquePairs{{{0, 1}, {1, 2}, {0, 2}}};
/// |τi| − |τj| of a pair at every step, N·m.
std::vector<double> TorqueDifference(const std::vector<EvalStep>& eval, std::pair<int, int> pair);

/// A torque axis fitted to the data of one or more runs, and the motor limits it shows.
struct TorqueAxis {
  double lo = -1.0;  ///< axis limits, N·m
  double hi = 1.0;
  bool limits_shown = false;  ///< the ± limits lie on the axis (else the title names them)
};
/// The torque axis of runs' three motor torques: the data with a small margin, widened to the
/// limits when they lie just beyond the data (NaN limits are left out).
TorqueAxis FitTorqueAxis(const std::vector<const std::vector<EvalStep>*>& runs,
                         const std::array<double, 3>& limit_nm);
/// An axis fitted to the torque differences of runs (a small margin, 0 included).
std::pair<double, double> FitDifferenceAxis(const std::vector<const std::vector<EvalStep>*>& runs);
/// "limit ±18 N·m" (one limit) or "limits ±18, 18, 9 N·m"; empty when every limit is NaN.
std::string LimitText(const std::array<double, 3>& limit_nm);

/// A laid-out panel's torque body: phase spans, the zero line, the ± limits when shown, the three
/// motor torques.
void DrawTorquePanel(Panel& panel, const std::vector<EvalStep>& eval, const PlotStyle& style,
                     const std::array<double, 3>& limit_nm, bool limits_shown);
/// A laid-out panel's torque differences: phase spans, the zero line, the three pairs.
void DrawDifferencePanel(Panel& panel, const std::vector<EvalStep>& eval, const PlotStyle& style);
/// Legend of the torque plots: the three motors, stance, swing, and the limit when drawn.
std::vector<LegendEntry> TorqueLegend(const PlotStyle& style, bool limit_line);
/// Legend of the torque differences: one entry per pair.
std::vector<LegendEntry> DifferenceLegend(const PlotStyle& style);
/// The colour of torque pair k (palette colours after the motors').
Rgb PairColour(const PlotStyle& style, int k);

}  // namespace render::detail
