#include "render/run_figures.h"

// The figures of one run folder: trajectory (paper Figures 3, 4), torque (Figures 5, 6), learning
// curve, and DrawRunFigures, which reads the folder and writes them all.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "render/canvas.h"
#include "render/figure_common.h"
#include "render/text.h"
#include "render/video.h"

namespace render {

using detail::Box;
using detail::Figure;
using detail::kMmPerM;
using detail::kPtPerMm;
using detail::LegendEntry;
using detail::LegendKind;
using detail::MeasureText;
using detail::Mix;
using detail::Panel;
using detail::TextRole;

namespace {

constexpr double kTwoColumnMm = 120.0;     // from this width on, figures lay panels side by side
constexpr double kWPanelShare = 0.42;      // one column: the rig-frame panel's share of the width
constexpr double kMaxGeometricRows = 2.5;  // a geometric panel's plot at most this many rows high
constexpr double kDifferenceRows = 0.85;   // the torque-difference panel, in panel heights
constexpr double kLearningRows = 0.75;     // one column: each learning panel, in panel heights
constexpr double kCompletionPad = 0.03;  // completion axis [−pad, 1 + pad] so 0 and 1 stay visible
constexpr double kPostureWidthFactor = 0.75;  // posture line width, in data line widths
constexpr double kSmallMarkerFactor = 0.6;    // gait and attempt dots, in marker radii
constexpr double kGaitWidthFactor = 3.0;      // target gait line width, in data line widths: a
                                              // light band the endpoint's path runs inside
constexpr double kBelowGround = 0.5;          // view below the ground line, share of the margin
constexpr double kHeadroom = 0.05;  // space above the highest point (the hip), share of its height
constexpr double kReturnDotShade = 0.35;  // single attempts' returns: the line colour this faded
constexpr double kStepsPerThousand = 1000.0;

bool TwoColumns(const PlotStyle& style) {
  return style.width_mm >= kTwoColumnMm;
}

// Postures: the foreground faded; thin and darker than the wide, light gait band.
Rgb PostureColour(const PlotStyle& style) {
  return Mix(style.foreground, style.background, style.posture_alpha);
}

// The trajectory of one frame: W (offset 0) or G (each record's ground offset).
struct FrameView {
  bool ground_frame = false;
  double Shift(double offset_m) const { return ground_frame ? offset_m : 0.0; }
};

// The ramps to draw in a frame, each with its x shift. In W each distinct ramp once; in G a ramp
// sits where the stance foot meets it: shifted by the ground offset of the cycle's stance point
// nearest the ramp's middle.
std::vector<std::pair<RampShape, double>> RampsInView(const std::vector<EvalStep>& eval,
                                                      const std::vector<GaitPoint>& gait,
                                                      FrameView view) {
  std::vector<std::pair<RampShape, double>> ramps;
  if (!view.ground_frame) {
    std::vector<RampShape> all;
    for (const auto& s : eval) all.push_back(s.ramp);
    for (const auto& g : gait) all.push_back(g.ramp);
    for (const RampShape& r : detail::DistinctRamps(all)) ramps.emplace_back(r, 0.0);
    return ramps;
  }
  for (const auto& [b, e] : detail::CycleRanges(gait)) {
    const RampShape& ramp = gait[b].ramp;
    if (!ramp.present()) continue;
    // The stance point nearest the ramp's middle: its offset is where the ramp lies under the
    // foot in G.
    const double middle = ramp.x0_m + ramp.base_m / 2;
    double shift = view.Shift(gait[b].ground_offset_m), best = 1e300;
    for (size_t i = b; i < e; ++i) {
      if (gait[i].stance && std::abs(gait[i].p_W.x - middle) < best) {
        best = std::abs(gait[i].p_W.x - middle);
        shift = view.Shift(gait[i].ground_offset_m);
      }
    }
    ramps.emplace_back(ramp, shift);
  }
  return ramps;
}

// Data limits (mm) of a geometric panel: the ground, the limb, the gait and the ramps, with a
// small margin (headroom over the hip) so no joint sits on the frame.
struct Limits {
  double x_lo = 1e300, x_hi = -1e300, y_lo = 0, y_hi = 0;
  void Add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x_lo = std::min(x_lo, x);
    x_hi = std::max(x_hi, x);
    y_lo = std::min(y_lo, y);
    y_hi = std::max(y_hi, y);
  }
};

Limits GeometricLimits(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                       FrameView view) {
  Limits m;
  for (const EvalStep& s : eval) {
    for (const Point2& p : s.joints_W) {
      m.Add((p.x + view.Shift(s.ground_offset_m)) * kMmPerM, p.y * kMmPerM);
    }
  }
  for (const GaitPoint& g : gait) {
    m.Add((g.p_W.x + view.Shift(g.ground_offset_m)) * kMmPerM, g.p_W.y * kMmPerM);
  }
  for (const auto& [r, shift] : RampsInView(eval, gait, view)) {
    for (const Point2& c : r.Corners()) m.Add((c.x + shift) * kMmPerM, c.y * kMmPerM);
  }
  if (!(m.x_lo < m.x_hi)) {
    m.x_lo = -1;
    m.x_hi = 1;
  }
  if (!(m.y_lo < m.y_hi)) m.y_hi = m.y_lo + 1;
  const double margin = kHeadroom * std::max(m.x_hi - m.x_lo, m.y_hi - m.y_lo);
  m.x_lo -= margin;
  m.x_hi += margin;
  m.y_hi += margin;
  m.y_lo -= margin * kBelowGround;  // the ground line clear of the frame
  return m;
}

void DrawGeometricPanel(Panel& panel, const std::vector<EvalStep>& eval,
                        const std::vector<GaitPoint>& gait, FrameView view,
                        const PlotStyle& style) {
  const Limits m = GeometricLimits(eval, gait, view);
  panel.SetXLimits(m.x_lo, m.x_hi);
  panel.SetYLimits(m.y_lo, m.y_hi);
  const auto ramps = RampsInView(eval, gait, view);
  panel.SetEqualAspect(true);
  panel.Layout();

  // Terrain under everything.
  for (const auto& [r, shift] : ramps) detail::DrawRamp(panel, r, shift, style);
  panel.HLine(0.0, style.terrain, style.line_width_pt);

  // Target gait.
  for (const auto& [b, e] : detail::CycleRanges(gait)) {
    std::vector<double> x, y;
    for (size_t i = b; i < e; ++i) {
      x.push_back((gait[i].p_W.x + view.Shift(gait[i].ground_offset_m)) * kMmPerM);
      y.push_back(gait[i].p_W.y * kMmPerM);
    }
    panel.Line(x, y, style.gait, style.line_width_pt * kGaitWidthFactor);
  }

  // Faded postures, then the endpoint's path on top.
  const Rgb posture = PostureColour(style);
  // In W every cycle's postures fall on top of each other: one cycle's (the first over a ramp, if
  // any) say as much without the clutter. In G they spread out along the walk.
  auto cycles = detail::CycleRanges(eval);
  if (!view.ground_frame && !cycles.empty()) {
    auto shown = cycles.front();
    for (const auto& range : cycles) {
      if (eval[range.first].ramp.present()) {
        shown = range;
        break;
      }
    }
    cycles = {shown};
  }
  for (const auto& [b, e] : cycles) {
    const int n = style.postures_per_cycle;
    for (int j = 0; j < n; ++j) {
      const size_t i = b + (e - b) * j / n;
      const EvalStep& s = eval[i];
      std::vector<double> x, y;
      for (const Point2& p : s.joints_W) {
        x.push_back((p.x + view.Shift(s.ground_offset_m)) * kMmPerM);
        y.push_back(p.y * kMmPerM);
      }
      panel.Line(x, y, posture, style.line_width_pt * kPostureWidthFactor);
      panel.Markers(x, y, posture, style.marker_radius_pt * kSmallMarkerFactor);
    }
  }
  for (const auto& [b, e] : detail::CycleRanges(eval)) {
    std::vector<double> x, y;
    for (size_t i = b; i < e; ++i) {
      const Point2& p = eval[i].joints_W[3];
      x.push_back((p.x + view.Shift(eval[i].ground_offset_m)) * kMmPerM);
      y.push_back(p.y * kMmPerM);
    }
    panel.Line(x, y, style.palette[0], style.line_width_pt);
  }
  panel.Finish();
}

// The margins a panel of this style puts around its plot (as Panel::Layout does, for the widest
// tick label `widest`), so that a figure can size equal-aspect panels before drawing them.
struct Margins {
  double left = 0, right = 0, top = 0, bottom = 0;
};
Margins PanelMargins(const PlotStyle& st, const std::string& widest) {
  const double pad = st.padding_pt, tick = st.tick_length_pt;
  const double body_h = MeasureText(st, "0", TextRole::kBody).height;
  const double label_h = MeasureText(st, "Ag", TextRole::kLabel).height;
  const double title_h = MeasureText(st, "Ag", TextRole::kTitle).height;
  const double tick_w = MeasureText(st, widest, TextRole::kBody).width;
  return {pad + label_h + pad + tick_w + pad / 2 + tick, pad + tick_w / 2, pad + title_h + pad / 2,
          tick + pad / 2 + body_h + pad / 2 + label_h + pad};
}

void RequireEval(const std::vector<EvalStep>& eval, const std::string& out) {
  if (eval.empty())
    throw std::runtime_error(out + ": no evaluation steps to draw (eval.csv empty)");
}

// The time axis of an evaluation: from 0 (or its start) to the end of its last span.
std::pair<double, double> TimeRange(const std::vector<EvalStep>& eval) {
  const double t_end = detail::PhaseSpans(eval).back().first.second;
  const double t0 = eval.front().t_s;
  return {detail::TimeAxisStart(t0, t_end), t_end > t0 ? t_end : t0 + 1};
}

// The distance from the endpoint to the gait path over time, at the error's own scale.
void DrawErrorPanel(Panel& p, const std::vector<EvalStep>& eval, const PlotStyle& style) {
  std::vector<double> t, err;
  double sum_sq = 0;
  int n = 0;
  for (const auto& s : eval) {
    t.push_back(s.t_s);
    err.push_back(s.path_err_m * kMmPerM);
    if (std::isfinite(s.path_err_m)) {
      sum_sq += err.back() * err.back();
      ++n;
    }
  }
  const double rms = n > 0 ? std::sqrt(sum_sq / n) : kNaN;
  char rms_text[64];
  std::snprintf(rms_text, sizeof rms_text, "rms %.2f mm", rms);
  p.SetTitle("error along the path");
  p.SetXLabel("time (s)");
  p.SetYLabel("path error (mm)");
  if (n > 0) p.AddLegend({rms_text, style.foreground, LegendKind::kDashed});
  const auto [t_lo, t_hi] = TimeRange(eval);
  p.SetXLimits(t_lo, t_hi);
  const auto [e_lo, e_hi] = detail::FittedRange(err, /*include_zero=*/true);
  p.SetYLimits(std::max(e_lo, 0.0), e_hi);  // a distance: nothing below 0 to show
  p.Layout();
  detail::DrawPhaseSpans(p, eval, style);
  p.Line(t, err, style.palette[0], style.line_width_pt);
  if (n > 0) p.HLine(rms, style.foreground, style.thin_line_pt, /*dashed=*/true);
  p.Finish();
}

}  // namespace

namespace {

// Each figure drawn and not yet saved: the Draw functions save it, CheckRunFigureLayout does not.
Figure TrajectoryFigure(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                        const PlotStyle& style) {
  const double width = style.width_mm * kPtPerMm;
  const double row_h = style.panel_height_mm * kPtPerMm;

  std::vector<LegendEntry> legend{{"target gait", style.gait, LegendKind::kLine, kGaitWidthFactor},
                                  {"endpoint path", style.palette[0], LegendKind::kLine},
                                  {"limb postures", PostureColour(style), LegendKind::kLine},
                                  {"ground", style.terrain, LegendKind::kLine}};
  bool any_ramp = false;
  for (const auto& g : gait) any_ramp = any_ramp || g.ramp.present();
  for (const auto& s : eval) any_ramp = any_ramp || s.ramp.present();
  if (any_ramp) legend.push_back({"ramp", detail::RampFill(style), LegendKind::kPatch});
  legend.push_back({"stance", style.stance_shade, LegendKind::kPatch});
  legend.push_back({"swing", style.swing_shade, LegendKind::kPatch});
  const std::string title = "Endpoint trajectory and limb postures";

  // Sizes from the data's aspect: a panel's plot is as wide as its data at the panel's scale.
  const Limits lw = GeometricLimits(eval, gait, FrameView{false});
  const Limits lg = GeometricLimits(eval, gait, FrameView{true});
  const double aspect_w = (lw.x_hi - lw.x_lo) / (lw.y_hi - lw.y_lo);  // x over y
  const double aspect_g = (lg.x_hi - lg.x_lo) / (lg.y_hi - lg.y_lo);
  const Margins m = PanelMargins(style, "\u2212000");
  const double margin_w = m.left + m.right, margin_h = m.top + m.bottom;
  const double header = detail::HeaderHeight(style, title, legend, width);

  Box box_w, box_g, box_err;
  if (TwoColumns(style)) {
    // W and G side by side at one plot height, the error under them.
    const double plot_h =
        std::min(kMaxGeometricRows * row_h, (width - 2 * margin_w) / (aspect_w + aspect_g));
    const double h = plot_h + margin_h;
    const double w_w = plot_h * aspect_w + margin_w;
    box_w = {0, header, w_w, h};
    box_g = {w_w, header, width - w_w, h};
    box_err = {0, header + h, width, row_h};
  } else {
    // G across the width; W and the error beside each other under it.
    const double g_h =
        std::min(kMaxGeometricRows * row_h, (width - margin_w) / aspect_g) + margin_h;
    const double w_w = width * kWPanelShare;
    const double w_h = std::min(kMaxGeometricRows * row_h, (w_w - margin_w) / aspect_w) + margin_h;
    box_g = {0, header, width, g_h};
    box_w = {0, header + g_h, w_w, w_h};
    box_err = {w_w, header + g_h, width - w_w, w_h};
  }
  const double height = std::max(box_err.bottom(), std::max(box_w.bottom(), box_g.bottom()));

  Figure fig(width, height, style);
  detail::DrawHeader(fig, title, legend);
  Panel w(fig, box_w);
  w.SetTitle("rig frame W");
  w.SetXLabel("$x_W$ (mm)");
  w.SetYLabel("$y$ (mm)");
  DrawGeometricPanel(w, eval, gait, FrameView{false}, style);
  Panel g(fig, box_g);
  g.SetTitle("walked out in the ground frame G");
  g.SetXLabel("$x_G = x_W$ + ground offset (mm)");
  g.SetYLabel("$y$ (mm)");
  DrawGeometricPanel(g, eval, gait, FrameView{true}, style);
  Panel e(fig, box_err);
  DrawErrorPanel(e, eval, style);
  return fig;
}

Figure TorqueFigure(const std::vector<EvalStep>& eval, const std::string& title,
                    const std::array<double, 3>& limit_nm, const PlotStyle& style) {
  const double width = style.width_mm * kPtPerMm;
  const double row_h = style.panel_height_mm * kPtPerMm;
  const detail::TorqueAxis axis = detail::FitTorqueAxis({&eval}, limit_nm);
  const auto legend = detail::TorqueLegend(style, axis.limits_shown);
  const double header = detail::HeaderHeight(style, title, legend, width);
  const double height = header + row_h * (1 + kDifferenceRows);

  Figure fig(width, height, style);
  detail::DrawHeader(fig, title, legend);
  const auto [t_lo, t_hi] = TimeRange(eval);

  Panel p(fig, {0, header, width, row_h});
  const std::string limit = detail::LimitText(limit_nm);
  p.SetTitle(limit.empty()       ? "motor torques"
             : axis.limits_shown ? "motor torques, " + limit
                                 : "motor torques (" + limit + ", beyond the axis)");
  p.SetYLabel("torque (N\u00B7m)");
  p.SetShowXTickLabels(false);
  p.SetXLimits(t_lo, t_hi);
  p.SetYLimits(axis.lo, axis.hi);

  Panel d(fig, {0, header + row_h, width, row_h * kDifferenceRows});
  d.SetTitle("differences the torque term acts on");
  d.SetXLabel("time (s)");
  d.SetYLabel("$|\u03C4_i| \u2212 |\u03C4_j|$ (N\u00B7m)");
  for (const auto& e : detail::DifferenceLegend(style)) d.AddLegend(e);
  d.SetXLimits(t_lo, t_hi);
  const auto [d_lo, d_hi] = detail::FitDifferenceAxis({&eval});
  d.SetYLimits(d_lo, d_hi);

  detail::AlignPlots({&p, &d});
  p.Layout();
  detail::DrawTorquePanel(p, eval, style, limit_nm, axis.limits_shown);
  p.Finish();
  d.Layout();
  detail::DrawDifferencePanel(d, eval, style);
  d.Finish();
  return fig;
}

Figure LearningCurveFigure(const std::vector<TrainAttempt>& train,
                           std::optional<int> cycles_to_converge, int window,
                           const PlotStyle& style) {
  std::vector<double> attempt, steps_k, completed, ret, eval, eval_rms, epsilon, loss;
  for (const TrainAttempt& a : train) {
    attempt.push_back(a.attempt);
    steps_k.push_back(a.total_steps / kStepsPerThousand);
    completed.push_back(a.completed ? 1.0 : 0.0);
    ret.push_back(a.episode_return);
    eval.push_back(a.eval_completion);
    eval_rms.push_back(a.eval_rms_mm);
    epsilon.push_back(a.epsilon);
    loss.push_back(a.loss);
  }
  const std::vector<double> rate = detail::MovingMean(completed, window);
  const std::vector<double> ret_mean = detail::MovingMean(ret, window);
  const bool any_eval = detail::AnyFinite(eval), any_rms = detail::AnyFinite(eval_rms);

  // The panels, top to bottom (one column) or in reading order (two).
  enum class Kind { kCompletion, kReturn, kTrackingRms, kLoss };
  std::vector<Kind> kinds{Kind::kCompletion, Kind::kReturn};
  if (any_rms) kinds.push_back(Kind::kTrackingRms);
  kinds.push_back(Kind::kLoss);
  const int cols = TwoColumns(style) ? 2 : 1;
  const int rows = (static_cast<int>(kinds.size()) + cols - 1) / cols;

  const double width = style.width_mm * kPtPerMm;
  const double row_h = style.panel_height_mm * kPtPerMm * (cols == 1 ? kLearningRows : 1.0);
  const std::string title = cycles_to_converge ? "Learning curve (converged at attempt " +
                                                     std::to_string(*cycles_to_converge) + ")"
                                               : "Learning curve (did not converge)";
  const Rgb converge_color = style.foreground;
  std::vector<LegendEntry> legend;
  if (cycles_to_converge) legend.push_back({"converged", converge_color, LegendKind::kDashed});
  const double pad = style.padding_pt;
  const double header = detail::HeaderHeight(style, title, legend, width);
  // The top row also holds the environment-step axis.
  const double top_axis = MeasureText(style, "0", TextRole::kBody).height +
                          MeasureText(style, "Ag", TextRole::kLabel).height + style.tick_length_pt +
                          pad;
  const double axis_h = detail::XAxisTextHeight(style);  // under the bottom row's plots
  const double height = header + top_axis + rows * row_h + axis_h;

  Figure fig(width, height, style);
  detail::DrawHeader(fig, title, legend);
  const double cell_w = width / cols;
  std::vector<std::unique_ptr<Panel>> panels;
  for (size_t k = 0; k < kinds.size(); ++k) {
    const int r = static_cast<int>(k) / cols, c = static_cast<int>(k) % cols;
    const bool top_row = r == 0, bottom_row = r == rows - 1 || k + cols >= kinds.size();
    const double y0 = header + (top_row ? 0 : top_axis + r * row_h);
    const double h = row_h + (top_row ? top_axis : 0) + (bottom_row ? axis_h : 0);
    auto& p = *panels.emplace_back(std::make_unique<Panel>(fig, Box{c * cell_w, y0, cell_w, h}));
    p.IncludeX(attempt.front());
    p.IncludeX(attempt.back());
    if (top_row) p.SetTopAxis(attempt, steps_k, "environment steps (thousands)");
    p.SetShowXTickLabels(bottom_row);
    if (bottom_row) p.SetXLabel("attempt");
    switch (kinds[k]) {
      case Kind::kCompletion:
        p.SetTitle("completion and exploration");
        p.SetYLabel("rate");
        p.AddLegend(
            {"last " + std::to_string(window) + " attempts", style.palette[0], LegendKind::kLine});
        if (any_eval) p.AddLegend({"greedy evaluation", style.palette[1], LegendKind::kMarker});
        p.AddLegend({"$\u03B5$", style.palette[2], LegendKind::kDashed});
        p.SetYLimits(-kCompletionPad, 1 + kCompletionPad);
        break;
      case Kind::kReturn: {
        p.SetTitle("return per attempt");
        p.SetYLabel("return");
        p.AddLegend({"attempt", Mix(style.palette[0], style.background, kReturnDotShade),
                     LegendKind::kMarker});
        p.AddLegend({"mean of " + std::to_string(window), style.palette[0], LegendKind::kLine});
        const auto [lo, hi] = detail::FittedRange(ret, false);
        p.SetYLimits(lo, hi);
        break;
      }
      case Kind::kTrackingRms: {
        p.SetTitle("greedy evaluation: tracking");
        p.SetYLabel("rms (mm)");
        const auto [lo, hi] = detail::FittedRange(eval_rms, true);
        p.SetYLimits(lo, hi);
        break;
      }
      case Kind::kLoss:
        p.SetTitle("mean TD loss");
        p.SetYLabel("loss (log scale)");
        p.SetLogY(true);
        p.Include({}, loss);
        break;
    }
  }
  // Each column shares its attempt axis: its plots line up.
  for (int c = 0; c < cols; ++c) {
    std::vector<Panel*> column;
    for (size_t k = c; k < panels.size(); k += cols) column.push_back(panels[k].get());
    detail::AlignPlots(column);
  }
  for (size_t k = 0; k < kinds.size(); ++k) {
    Panel& p = *panels[k];
    p.Layout();
    if (cycles_to_converge) p.VLine(*cycles_to_converge, converge_color, style.thin_line_pt, true);
    switch (kinds[k]) {
      case Kind::kCompletion:
        p.Line(attempt, epsilon, style.palette[2], style.line_width_pt, /*dashed=*/true);
        p.Line(attempt, rate, style.palette[0], style.line_width_pt);
        p.Markers(attempt, eval, style.palette[1], style.marker_radius_pt);
        break;
      case Kind::kReturn:
        p.Markers(attempt, ret, Mix(style.palette[0], style.background, kReturnDotShade),
                  style.marker_radius_pt * kSmallMarkerFactor);
        p.Line(attempt, ret_mean, style.palette[0], style.line_width_pt);
        break;
      case Kind::kTrackingRms: {
        // Evaluations are sparse: join them, skipping the attempts between.
        std::vector<double> x, y;
        for (size_t i = 0; i < attempt.size(); ++i) {
          if (!std::isfinite(eval_rms[i])) continue;
          x.push_back(attempt[i]);
          y.push_back(eval_rms[i]);
        }
        p.Line(x, y, style.palette[1], style.line_width_pt);
        p.Markers(x, y, style.palette[1], style.marker_radius_pt);
        break;
      }
      case Kind::kLoss:
        if (detail::AnyFinite(loss)) {
          p.Line(attempt, loss, style.palette[3], style.line_width_pt);
        } else {
          p.Annotate((p.x_lo() + p.x_hi()) / 2, std::sqrt(p.y_lo() * p.y_hi()), "no learning steps",
                     detail::HAlign::kCenter, detail::VAlign::kCenter, style.foreground);
        }
        break;
    }
    p.Finish();
  }
  return fig;
}

// A stand-in run as wide in its numbers as a real one: two cycles of a 100 mm stride under a limb
// of three 0.1 m links, torques of ±5 N·m, three-digit attempts and six-digit steps.
struct StandInRun {
  std::vector<EvalStep> eval;
  std::vector<GaitPoint> gait;
  std::vector<TrainAttempt> train;
};

StandInRun MakeStandInRun() {
  constexpr int kCycles = 2, kStepsPerCycle = 100, kAttempts = 300;
  constexpr double kPeriod_s = 0.01, kStride_m = 0.1, kLift_m = 0.02, kFoot_m = -0.25;
  StandInRun run;
  for (int c = 0; c < kCycles; ++c) {
    for (int k = 0; k < kStepsPerCycle; ++k) {
      const double phase = static_cast<double>(k) / kStepsPerCycle;
      const bool stance = phase < 0.5;
      const double x = stance ? kStride_m * (0.5 - 2 * phase) : kStride_m * (2 * phase - 1.5);
      const double y = kFoot_m + (stance ? 0.0 : kLift_m * std::sin(2 * std::numbers::pi * phase));
      EvalStep step;
      step.cycle = c;
      step.step = c * kStepsPerCycle + k;
      step.t_s = step.step * kPeriod_s;
      step.stance = stance;
      step.target_W = {x, y};
      step.joints_W = {Point2{0.0, 0.0}, Point2{0.05, -0.09}, Point2{x / 2, -0.17},
                       Point2{x + 0.0005, y}};
      step.ground_offset_m = c * kStride_m;
      step.tau_nm = {5 * std::sin(2 * std::numbers::pi * phase),
                     -4 * std::cos(2 * std::numbers::pi * phase), 2.5};
      step.path_err_m = 0.0005 * (1 + std::sin(6 * std::numbers::pi * phase));
      run.eval.push_back(step);
      run.gait.push_back({c, k, {x, y}, stance, step.ground_offset_m, {}});
    }
  }
  for (int a = 1; a <= kAttempts; ++a) {
    TrainAttempt t;
    t.attempt = a;
    t.total_steps = 1000LL * a;
    t.completed = a > kAttempts / 2;
    t.episode_return = -250.0 + a;
    t.epsilon = std::max(0.05, 1.0 - 2.0 * a / kAttempts);
    t.loss = 0.1 / a;
    if (a % 10 == 0) {
      t.eval_completion = t.completed ? 1.0 : 0.5;
      t.eval_rms_mm = 100.0 / a;
    }
    run.train.push_back(t);
  }
  return run;
}

}  // namespace

void DrawTrajectory(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                    const std::string& out, const PlotStyle& style) {
  RequireEval(eval, out);
  base::Check(style, "render");
  TrajectoryFigure(eval, gait, style).Save(out);
}

void DrawTorque(const std::vector<EvalStep>& eval, const std::string& out, const std::string& title,
                const std::array<double, 3>& limit_nm, const PlotStyle& style) {
  RequireEval(eval, out);
  base::Check(style, "render");
  TorqueFigure(eval, title, limit_nm, style).Save(out);
}

void DrawLearningCurve(const std::vector<TrainAttempt>& train,
                       std::optional<int> cycles_to_converge, int window, const std::string& out,
                       const PlotStyle& style) {
  if (train.empty()) throw std::runtime_error(out + ": no training attempts to draw");
  if (window < 1) {
    throw std::runtime_error(out + ": learning window " + std::to_string(window) +
                             " must be at least 1");
  }
  base::Check(style, "render");
  LearningCurveFigure(train, cycles_to_converge, window, style).Save(out);
}

void CheckRunFigureLayout(const RunFigureOptions& options) {
  base::Check(options, "render");
  // One back end is enough to lay out (the text is measured apart from the back ends).
  PlotStyle style = options.style;
  style.format = {"svg"};
  static const StandInRun run = MakeStandInRun();
  const std::array<double, 3> limit_nm{12.0, 12.0, 12.0};
  const struct {
    const char* name;
    std::function<void()> lay_out;
  } figures[] = {
      {"trajectory", [&] { TrajectoryFigure(run.eval, run.gait, style); }},
      {"torque",
       [&] { TorqueFigure(run.eval, "Motor torques: a stand-in, simulation", limit_nm, style); }},
      {"learning curve",
       [&] { LearningCurveFigure(run.train, 150, options.learning_window, style); }},
  };
  for (const auto& figure : figures) {
    try {
      figure.lay_out();
    } catch (const PanelTooSmall& e) {
      throw PanelTooSmall(std::string("the ") + figure.name + " figure: " + e.what());
    }
  }
}

void DrawRunFigures(const std::string& run_dir, double control_period_s,
                    const RunFigureOptions& options, const RunContext& context) {
  base::Check(options, "render");
  const PlotStyle& style = options.style;
  namespace fs = std::filesystem;
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(run_dir + ": not a run folder");
  const std::vector<EvalStep> eval = ReadEvalCsv((dir / "eval.csv").string());
  const std::vector<GaitPoint> gait = ReadGaitCsv((dir / "gait.csv").string());
  if (eval.empty()) throw std::runtime_error((dir / "eval.csv").string() + ": no data rows");
  const fs::path figures = dir / "figures";

  std::optional<RunSummary> summary;
  if (fs::exists(dir / "summary.json")) summary = ReadSummaryJson((dir / "summary.json").string());
  std::string torque_title = "Motor torques";
  std::string about;
  if (summary && !summary->name.empty()) about = detail::EscapeMarkup(summary->name);
  if (!context.source.empty()) {
    about += (about.empty() ? "" : ", ") + detail::EscapeMarkup(context.source);
  }
  if (!about.empty()) torque_title += ": " + about;

  const auto check_stop = [&](const char* next) {
    if (context.stop_requested && context.stop_requested()) {
      throw DrawingStopped(run_dir + ": stopped before the " + next);
    }
  };
  check_stop("trajectory figure");
  DrawTrajectory(eval, gait, (figures / "trajectory").string(), style);
  check_stop("torque figure");
  DrawTorque(eval, (figures / "torque").string(), torque_title, context.torque_limit_nm, style);
  if (fs::exists(dir / "train.csv")) {
    check_stop("learning curve");
    if (!summary)
      throw std::runtime_error((dir / "summary.json").string() + ": cannot open the file");
    const std::vector<TrainAttempt> train = ReadTrainCsv((dir / "train.csv").string());
    if (train.empty()) throw std::runtime_error((dir / "train.csv").string() + ": no data rows");
    DrawLearningCurve(train, summary->cycles_to_converge, options.learning_window,
                      (figures / "learning_curve").string(), style);
  }
  if (options.video) {
    WriteRolloutVideo(eval, gait, (figures / "rollout.mp4").string(), options.video_every_n_steps,
                      control_period_s, style, context.stop_requested);
  }
}

}  // namespace render
