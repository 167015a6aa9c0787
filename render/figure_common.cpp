#include "render/figure_common.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace render::detail {
namespace {

constexpr double kSameRampTolM = 1e-6;  // ramps this close are the same ramp
constexpr double kRampFillAlpha = 0.3;  // terrain colour share in the ramp's fill
constexpr double kSnapToZero = 0.05;    // a time axis starting this close to 0 (share) starts at 0

template <typename Record>
std::vector<std::pair<size_t, size_t>> Ranges(const std::vector<Record>& records) {
  std::vector<std::pair<size_t, size_t>> ranges;
  size_t begin = 0;
  for (size_t i = 1; i <= records.size(); ++i) {
    if (i == records.size() || records[i].cycle != records[begin].cycle) {
      if (i > begin) ranges.emplace_back(begin, i);
      begin = i;
    }
  }
  return ranges;
}

}  // namespace

std::vector<std::pair<size_t, size_t>> CycleRanges(const std::vector<EvalStep>& eval) {
  return Ranges(eval);
}

std::vector<std::pair<size_t, size_t>> CycleRanges(const std::vector<GaitPoint>& gait) {
  return Ranges(gait);
}

std::vector<RampShape> DistinctRamps(const std::vector<RampShape>& ramps) {
  std::vector<RampShape> out;
  for (const RampShape& r : ramps) {
    if (!r.present()) continue;
    bool seen = false;
    for (const RampShape& o : out) {
      seen = seen || (std::abs(o.x0_m - r.x0_m) < kSameRampTolM &&
                      std::abs(o.base_m - r.base_m) < kSameRampTolM &&
                      std::abs(o.height_m - r.height_m) < kSameRampTolM &&
                      std::abs(o.run_m - r.run_m) < kSameRampTolM);
    }
    if (!seen) out.push_back(r);
  }
  return out;
}

void IncludeRamp(Panel& panel, const RampShape& ramp, double x_shift_m) {
  if (!ramp.present()) return;
  for (const Point2& c : ramp.Corners()) {
    panel.IncludeX((c.x + x_shift_m) * kMmPerM);
    panel.IncludeY(c.y * kMmPerM);
  }
}

Rgb RampFill(const PlotStyle& style) {
  return Mix(style.terrain, style.background, kRampFillAlpha);
}

void DrawRamp(Panel& panel, const RampShape& ramp, double x_shift_m, const PlotStyle& style) {
  if (!ramp.present()) return;
  std::vector<double> x, y;
  for (const Point2& c : ramp.Corners()) {
    x.push_back((c.x + x_shift_m) * kMmPerM);
    y.push_back(c.y * kMmPerM);
  }
  panel.FillPolygon(x, y, RampFill(style));
  x.push_back(x.front());
  y.push_back(y.front());
  panel.Line(x, y, style.terrain, style.thin_line_px);
}

void EnsureParentFolder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw std::runtime_error(parent.string() + ": cannot create the folder: " + ec.message());
}

double DrawHeader(Figure& fig, const std::string& title, const std::vector<LegendEntry>& legend) {
  const double pad = fig.ToDraw(fig.style().padding_px);
  double y = fig.DrawTitle(title) + pad / 2;
  if (!legend.empty()) {
    const double width = fig.image().cols - 2 * pad;
    const double h = fig.LegendHeight(legend, width);
    // Centred under the title, like the title.
    const double x = std::max(pad, (fig.image().cols - fig.LegendWidth(legend, width)) / 2);
    fig.DrawLegend(legend, {x, y}, width);
    y += h;
  }
  return y / fig.k();  // style px
}

double TimeAxisStart(double t0, double t_end) {
  // A log whose first row is at t = one control step starts the axis at 0, where time began.
  return t0 > 0 && t0 < kSnapToZero * (t_end - t0) ? 0.0 : t0;
}

// Stance and swing spans [t0, t1) of an evaluation, from the phase column.
std::vector<std::pair<std::pair<double, double>, bool>> PhaseSpans(
    const std::vector<EvalStep>& eval) {
  std::vector<std::pair<std::pair<double, double>, bool>> spans;
  if (eval.empty()) return spans;
  const double dt = eval.size() > 1 ? (eval.back().t_s - eval.front().t_s) / (eval.size() - 1) : 0;
  size_t begin = 0;
  for (size_t i = 1; i <= eval.size(); ++i) {
    if (i == eval.size() || eval[i].stance != eval[begin].stance) {
      const double t1 = i < eval.size() ? eval[i].t_s : eval.back().t_s + dt;
      spans.push_back({{eval[begin].t_s, t1}, eval[begin].stance});
      begin = i;
    }
  }
  return spans;
}

// The torque panel body shared by the torque figure and the comparison.
void DrawTorquePanel(Panel& panel, const std::vector<EvalStep>& eval, const PlotStyle& style) {
  for (const auto& [span, stance] : PhaseSpans(eval)) {
    panel.VSpan(span.first, span.second, stance ? style.stance_shade : style.swing_shade);
  }
  panel.HLine(0.0, style.foreground, style.thin_line_px);
  std::vector<double> t;
  for (const auto& s : eval) t.push_back(s.t_s);
  for (int j = 0; j < 3; ++j) {
    std::vector<double> tau;
    for (const auto& s : eval) tau.push_back(s.tau_nm[j]);
    panel.Line(t, tau, style.palette[j], style.line_width_px);
  }
}

std::vector<LegendEntry> TorqueLegend(const PlotStyle& style) {
  return {{"J1 hip", style.palette[0], LegendKind::kLine},
          {"J2 knee", style.palette[1], LegendKind::kLine},
          {"J3 ankle", style.palette[2], LegendKind::kLine},
          {"stance", style.stance_shade, LegendKind::kPatch},
          {"swing", style.swing_shade, LegendKind::kPatch}};
}

}  // namespace render::detail
