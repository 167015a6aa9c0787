#include "render/figure_common.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <tuple>

namespace render::detail {
namespace {

constexpr double kSameRampTolM = 1e-6;  // ramps this close are the same ramp
constexpr double kRampFillAlpha = 0.3;  // terrain colour share in the ramp's fill
constexpr double kSnapToZero = 0.05;    // a time axis starting this close to 0 (share) starts at 0
constexpr double kAxisMargin = 0.05;    // a fitted axis's margin each side, share of the data span
constexpr double kFlatSpan = 1e-6;      // a flat data range is widened to this, N·m
constexpr double kLimitReach = 0.35;    // a limit at most this share beyond the data is drawn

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
  panel.Line(x, y, style.terrain, style.thin_line_pt);
}

void EnsureParentFolder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw std::runtime_error(parent.string() + ": cannot create the folder: " + ec.message());
}

double DrawHeader(Figure& fig, const std::string& title, const std::vector<LegendEntry>& legend) {
  const double pad = fig.style().padding_pt;
  double y = title.empty() ? pad : fig.DrawTitle(title) + pad / 2;
  if (!legend.empty()) {
    const double width = fig.width_pt() - 2 * pad;
    // Each row centred under the title, like the title.
    y += fig.DrawLegend(legend, {pad, y}, width, /*centred=*/true);
  }
  return y;
}

double HeaderHeight(const PlotStyle& style, const std::string& title,
                    const std::vector<LegendEntry>& legend, double width_pt) {
  const double pad = style.padding_pt;
  double h =
      title.empty() ? pad : pad + MeasureText(style, title, TextRole::kTitle).height + pad / 2;
  if (!legend.empty()) {
    PlotStyle measuring = style;
    measuring.format = {"svg"};  // the cheapest back end: nothing is drawn
    h += Figure(1, 1, measuring).LegendHeight(legend, width_pt - 2 * pad);
  }
  return h;
}

namespace {
double PanelHeight(const PlotStyle& style, double rows) {
  return style.panel_height_mm * kPtPerMm * rows;
}
}  // namespace

HeadedPanelFigure::HeadedPanelFigure(const PlotStyle& style, const std::string& title,
                                     const std::vector<LegendEntry>& legend, double rows)
    : header(HeaderHeight(style, title, legend, style.width_mm * kPtPerMm)),
      fig(style.width_mm * kPtPerMm, header + PanelHeight(style, rows), style),
      // The header is drawn before the panel is made, as each figure did by hand.
      panel((DrawHeader(fig, title, legend), fig),
            {0, header, style.width_mm * kPtPerMm, PanelHeight(style, rows)}) {}

double XAxisTextHeight(const PlotStyle& style) {
  // As Panel::Layout's bottom margin: tick labels, then the title under them.
  return MeasureText(style, "0", TextRole::kBody).height + style.padding_pt / 2 +
         MeasureText(style, "Ag", TextRole::kLabel).height;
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

void DrawPhaseSpans(Panel& panel, const std::vector<EvalStep>& eval, const PlotStyle& style) {
  for (const auto& [span, stance] : PhaseSpans(eval)) {
    panel.VSpan(span.first, span.second, stance ? style.stance_shade : style.swing_shade);
  }
}

std::vector<double> TorqueDifference(const std::vector<EvalStep>& eval, std::pair<int, int> pair) {
  std::vector<double> d;
  d.reserve(eval.size());
  for (const auto& s : eval)
    d.push_back(std::abs(s.tau_nm[pair.first]) - std::abs(s.tau_nm[pair.second]));
  return d;
}

namespace {

// Finite data range of runs through f(step, out): {+inf, -inf} when there is none.
template <class F>
std::pair<double, double> DataRange(const std::vector<const std::vector<EvalStep>*>& runs, F f) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::vector<double> values;
  for (const auto* run : runs) {
    for (const EvalStep& s : *run) {
      values.clear();
      f(s, values);
      for (double v : values) {
        if (!std::isfinite(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  return {lo, hi};
}

// [lo, hi] with a margin of kAxisMargin of the span each side (a unit span when empty or flat).
std::pair<double, double> WithMargin(double lo, double hi) {
  if (!(lo <= hi)) return {-1.0, 1.0};
  if (hi - lo < kFlatSpan) {
    lo -= kFlatSpan / 2;
    hi += kFlatSpan / 2;
  }
  const double m = kAxisMargin * (hi - lo);
  return {lo - m, hi + m};
}

}  // namespace

std::pair<double, double> FittedRange(const std::vector<double>& values, bool include_zero) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (include_zero && lo <= hi) {
    lo = std::min(lo, 0.0);
    hi = std::max(hi, 0.0);
  }
  return WithMargin(lo, hi);
}

std::vector<double> MovingMean(const std::vector<double>& v, int window) {
  std::vector<double> out(v.size(), kNaN);
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (std::isfinite(v[i])) {
      sum += v[i];
      ++n;
    }
    if (i >= static_cast<size_t>(window) && std::isfinite(v[i - window])) {
      sum -= v[i - window];
      --n;
    }
    if (n > 0) out[i] = sum / n;
  }
  return out;
}

bool AnyFinite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

TorqueAxis FitTorqueAxis(const std::vector<const std::vector<EvalStep>*>& runs,
                         const std::array<double, 3>& limit_nm) {
  auto [lo, hi] = DataRange(runs, [](const EvalStep& s, std::vector<double>& out) {
    out.assign(s.tau_nm.begin(), s.tau_nm.end());
  });
  TorqueAxis axis;
  double limit = 0;
  for (double l : limit_nm) {
    if (std::isfinite(l)) limit = std::max(limit, l);
  }
  const double reach = std::max(std::abs(lo), std::abs(hi));
  // A limit just beyond the data is worth the space it costs; one far beyond would squash the data
  // into a strip, so the panel's title names it instead.
  if (limit > 0 && std::isfinite(reach) && limit <= reach * (1 + kLimitReach)) {
    axis.limits_shown = true;
    lo = std::min(lo, -limit);
    hi = std::max(hi, limit);
  }
  std::tie(axis.lo, axis.hi) = WithMargin(lo, hi);
  return axis;
}

std::pair<double, double> FitDifferenceAxis(const std::vector<const std::vector<EvalStep>*>& runs) {
  auto [lo, hi] = DataRange(runs, [](const EvalStep& s, std::vector<double>& out) {
    out.clear();
    for (const auto& [i, j] : kTorquePairs)
      out.push_back(std::abs(s.tau_nm[i]) - std::abs(s.tau_nm[j]));
  });
  if (lo <= hi) {
    lo = std::min(lo, 0.0);
    hi = std::max(hi, 0.0);
  }
  return WithMargin(lo, hi);
}

std::string LimitText(const std::array<double, 3>& limit_nm) {
  std::vector<double> finite;
  for (double l : limit_nm) {
    if (std::isfinite(l)) finite.push_back(l);
  }
  if (finite.empty()) return "";
  auto number = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return std::string(buffer);
  };
  const bool same = std::all_of(finite.begin(), finite.end(),
                                [&](double l) { return std::abs(l - finite[0]) < 1e-9; });
  if (same) return "limit \u00B1" + number(finite[0]) + " N\u00B7m";
  std::string s = "limits \u00B1";
  for (size_t i = 0; i < limit_nm.size(); ++i) {
    s += (i > 0 ? ", " : "") + (std::isfinite(limit_nm[i]) ? number(limit_nm[i]) : "\u2013");
  }
  return s + " N\u00B7m";
}

Rgb PairColour(const PlotStyle& style, int k) {
  return style.palette[(3 + k) % style.palette.size()];
}

void DrawTorquePanel(Panel& panel, const std::vector<EvalStep>& eval, const PlotStyle& style,
                     const std::array<double, 3>& limit_nm, bool limits_shown) {
  DrawPhaseSpans(panel, eval, style);
  panel.HLine(0.0, style.foreground, style.thin_line_pt);
  if (limits_shown) {
    for (int j = 0; j < 3; ++j) {
      if (!std::isfinite(limit_nm[j])) continue;
      for (double sign : {-1.0, 1.0}) {
        panel.HLine(sign * limit_nm[j], style.foreground, style.thin_line_pt, /*dashed=*/true);
      }
    }
  }
  std::vector<double> t;
  for (const auto& s : eval) t.push_back(s.t_s);
  for (int j = 0; j < 3; ++j) {
    std::vector<double> tau;
    for (const auto& s : eval) tau.push_back(s.tau_nm[j]);
    panel.Line(t, tau, style.palette[j], style.line_width_pt);
  }
}

void DrawDifferencePanel(Panel& panel, const std::vector<EvalStep>& eval, const PlotStyle& style) {
  DrawPhaseSpans(panel, eval, style);
  panel.HLine(0.0, style.foreground, style.thin_line_pt);
  std::vector<double> t;
  for (const auto& s : eval) t.push_back(s.t_s);
  for (int k = 0; k < static_cast<int>(kTorquePairs.size()); ++k) {
    panel.Line(t, TorqueDifference(eval, kTorquePairs[k]), PairColour(style, k),
               style.line_width_pt);
  }
}

std::vector<LegendEntry> TorqueLegend(const PlotStyle& style, bool limit_line) {
  std::vector<LegendEntry> legend{{"$\u03C4_1$ hip", style.palette[0], LegendKind::kLine},
                                  {"$\u03C4_2$ knee", style.palette[1], LegendKind::kLine},
                                  {"$\u03C4_3$ ankle", style.palette[2], LegendKind::kLine},
                                  {"stance", style.stance_shade, LegendKind::kPatch},
                                  {"swing", style.swing_shade, LegendKind::kPatch}};
  if (limit_line) legend.push_back({"motor limit", style.foreground, LegendKind::kDashed});
  return legend;
}

std::vector<LegendEntry> DifferenceLegend(const PlotStyle& style) {
  std::vector<LegendEntry> legend;
  for (int k = 0; k < static_cast<int>(kTorquePairs.size()); ++k) {
    const auto [i, j] = kTorquePairs[k];
    legend.push_back(
        {"$|\u03C4_" + std::to_string(i + 1) + "| \u2212 |\u03C4_" + std::to_string(j + 1) + "|$",
         PairColour(style, k), LegendKind::kLine});
  }
  return legend;
}

}  // namespace render::detail
