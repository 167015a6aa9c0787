#pragma once
/// Internal to render: pieces shared by the figure files (terrain, cycles, unit conversion).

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

/// Draws a figure title and a legend spanning the figure under it; returns the y (style px) where
/// the panels may start.
double DrawHeader(Figure& fig, const std::string& title, const std::vector<LegendEntry>& legend);

/// Stance and swing spans ([t0, t1) in s, stance?) of an evaluation, from its phase column.
std::vector<std::pair<std::pair<double, double>, bool>> PhaseSpans(
    const std::vector<EvalStep>& eval);
/// A laid-out panel's torque body: phase spans, the zero line, the three motor torques.
void DrawTorquePanel(Panel& panel, const std::vector<EvalStep>& eval, const PlotStyle& style);
/// Where a time axis starts: at 0 when the data starts within a few percent of the span after 0.
double TimeAxisStart(double t0, double t_end);
/// Legend of the torque plots: the three motors, stance, swing.
std::vector<LegendEntry> TorqueLegend(const PlotStyle& style);

}  // namespace render::detail
