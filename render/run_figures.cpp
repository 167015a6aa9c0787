#include "render/run_figures.h"

// The figures of one run folder: trajectory (paper Figures 3, 4), torque (Figures 5, 6), learning
// curve, and DrawRunFigures, which reads the folder and writes them all.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "render/canvas.h"
#include "render/figure_common.h"
#include "render/video.h"

namespace render {

using detail::Figure;
using detail::kMmPerM;
using detail::LegendEntry;
using detail::LegendKind;
using detail::Mix;
using detail::Panel;

namespace {

constexpr double kTrajectoryHeightFactor = 1.6;  // trajectory figure height, in panel heights
// Width a trajectory panel needs besides its plot area (axis labels, ticks), style px; generous
// so that equal aspect widens x rather than the shared y range.
constexpr double kGeometricMarginPx = 110.0;
constexpr double kGeometricSlack = 1.08;  // extra plot width over the data's aspect
constexpr double kGeometricTopPx = 70.0;  // panel title and bottom axis text, style px
constexpr double kMinGeometricPanelPx = 260.0;
constexpr double kLearningWidthFactor = 1.4;  // learning-curve figure width, in panel widths
constexpr int kLearningRows = 2;
constexpr int kLearningCols = 2;
constexpr double kCompletionPad = 0.03;  // completion axis [−pad, 1 + pad] so 0 and 1 stay visible
constexpr double kPostureWidthFactor = 0.75;  // posture line width, in data line widths
constexpr double kSmallMarkerFactor = 0.6;    // gait and attempt dots, in marker radii
constexpr double kGaitWidthFactor = 2.5;      // target gait line width, in data line widths: a
                                              // light band the endpoint's path runs inside
constexpr double kBelowGround = 0.5;          // view below the ground line, share of the margin
constexpr double kHeadroom = 0.05;  // space above the highest point (the hip), share of its height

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
  panel.HLine(0.0, style.terrain, style.line_width_px);

  // Target gait.
  for (const auto& [b, e] : detail::CycleRanges(gait)) {
    std::vector<double> x, y;
    for (size_t i = b; i < e; ++i) {
      x.push_back((gait[i].p_W.x + view.Shift(gait[i].ground_offset_m)) * kMmPerM);
      y.push_back(gait[i].p_W.y * kMmPerM);
    }
    panel.Line(x, y, style.gait, style.line_width_px * kGaitWidthFactor);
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
      panel.Line(x, y, posture, style.line_width_px * kPostureWidthFactor);
      panel.Markers(x, y, posture, style.marker_radius_px * kSmallMarkerFactor);
    }
  }
  for (const auto& [b, e] : detail::CycleRanges(eval)) {
    std::vector<double> x, y;
    for (size_t i = b; i < e; ++i) {
      const Point2& p = eval[i].joints_W[3];
      x.push_back((p.x + view.Shift(eval[i].ground_offset_m)) * kMmPerM);
      y.push_back(p.y * kMmPerM);
    }
    panel.Line(x, y, style.palette[0], style.line_width_px);
  }
  panel.Finish();
}

}  // namespace

namespace {

void RequireEval(const std::vector<EvalStep>& eval, const std::string& out) {
  if (eval.empty())
    throw std::runtime_error(out + ": no evaluation steps to draw (eval.csv empty)");
}

}  // namespace

void DrawTrajectory(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                    const std::string& out_png, const PlotStyle& style) {
  RequireEval(eval, out_png);
  base::Check(style, "render");
  const double height = style.panel_height_px * kTrajectoryHeightFactor;

  std::vector<LegendEntry> legend{{"target gait", style.gait, LegendKind::kLine, kGaitWidthFactor},
                                  {"endpoint path", style.palette[0], LegendKind::kLine},
                                  {"limb postures", PostureColour(style), LegendKind::kLine},
                                  {"ground", style.terrain, LegendKind::kLine}};
  bool any_ramp = false;
  for (const auto& g : gait) any_ramp = any_ramp || g.ramp.present();
  for (const auto& s : eval) any_ramp = any_ramp || s.ramp.present();
  if (any_ramp) legend.push_back({"ramp", detail::RampFill(style), LegendKind::kPatch});

  // Panel widths follow the data's aspect at the shared height.
  const Limits lw = GeometricLimits(eval, gait, FrameView{false});
  const Limits lg = GeometricLimits(eval, gait, FrameView{true});
  const double xw = lw.x_hi - lw.x_lo, yw = lw.y_hi - lw.y_lo;
  const double xg = lg.x_hi - lg.x_lo, yg = lg.y_hi - lg.y_lo;
  const double plot_h = height - kGeometricTopPx * 2;
  const double width_w =
      std::max(kMinGeometricPanelPx, kGeometricMarginPx + plot_h * xw / yw * kGeometricSlack);
  const double width_g =
      std::max(kMinGeometricPanelPx, kGeometricMarginPx + plot_h * xg / yg * kGeometricSlack);

  Figure fig(static_cast<int>(std::ceil(width_w + width_g)), static_cast<int>(height), style);
  const double top = detail::DrawHeader(fig, "Endpoint trajectory and limb postures", legend);
  Panel w(fig, {0, top, width_w, height - top});
  w.SetTitle("rig frame W");
  w.SetXLabel("x_W (mm)");
  w.SetYLabel("y (mm)");
  DrawGeometricPanel(w, eval, gait, FrameView{false}, style);
  Panel g(fig, {width_w, top, width_g, height - top});
  g.SetTitle("ground frame G");
  g.SetXLabel("x_G = x_W + ground offset (mm)");
  g.SetYLabel("y (mm)");
  DrawGeometricPanel(g, eval, gait, FrameView{true}, style);
  detail::EnsureParentFolder(out_png);
  fig.Save(out_png);
}

void DrawTorque(const std::vector<EvalStep>& eval, const std::string& out_png,
                const std::string& title, const PlotStyle& style) {
  RequireEval(eval, out_png);
  base::Check(style, "render");
  Figure fig(style.panel_width_px, style.panel_height_px, style);
  Panel p(fig, {0, 0, double(style.panel_width_px), double(style.panel_height_px)});
  p.SetTitle(title);
  p.SetXLabel("time (s)");
  p.SetYLabel("torque (N·m)");
  for (const auto& e : detail::TorqueLegend(style)) p.AddLegend(e);
  for (const auto& s : eval) {
    for (double v : s.tau_nm) p.IncludeY(v);
  }
  // The time axis ends where the data ends (nice ticks inside): rounding out to a 1-2-5 tick
  // can waste a fifth of the width.
  const auto spans = detail::PhaseSpans(eval);
  const double t_end = spans.back().first.second;
  p.SetXLimits(detail::TimeAxisStart(eval.front().t_s, t_end),
               t_end > eval.front().t_s ? t_end : eval.front().t_s + 1);
  p.IncludeY(0.0);
  p.Layout();
  detail::DrawTorquePanel(p, eval, style);
  p.Finish();
  detail::EnsureParentFolder(out_png);
  fig.Save(out_png);
}

void DrawLearningCurve(const std::vector<TrainAttempt>& train,
                       std::optional<int> cycles_to_converge, int window,
                       const std::string& out_png, const PlotStyle& style) {
  if (train.empty()) throw std::runtime_error(out_png + ": no training attempts to draw");
  if (window < 1) {
    throw std::runtime_error(out_png + ": learning window " + std::to_string(window) +
                             " must be at least 1");
  }
  base::Check(style, "render");
  const double width = style.panel_width_px * kLearningWidthFactor;
  const double height = style.panel_height_px * kLearningRows;
  Figure fig(static_cast<int>(width), static_cast<int>(height), style);

  std::vector<double> attempt, rate, eval, reached, epsilon, loss;
  double completed_in_window = 0;
  for (size_t i = 0; i < train.size(); ++i) {
    const TrainAttempt& a = train[i];
    attempt.push_back(a.attempt);
    completed_in_window += a.completed ? 1 : 0;
    if (i >= static_cast<size_t>(window))
      completed_in_window -= train[i - window].completed ? 1 : 0;
    rate.push_back(completed_in_window / std::min<double>(window, i + 1));
    eval.push_back(a.eval_completion);
    reached.push_back(a.points_reached);
    epsilon.push_back(a.epsilon);
    loss.push_back(a.loss);
  }
  const Rgb converge_color = style.foreground;
  const std::string title = cycles_to_converge ? "Learning curve (converged at attempt " +
                                                     std::to_string(*cycles_to_converge) + ")"
                                               : "Learning curve (did not converge)";
  std::vector<LegendEntry> legend;
  if (cycles_to_converge) legend.push_back({"converged", converge_color, LegendKind::kDashed});
  const double top = detail::DrawHeader(fig, title, legend);
  const double cell_w = width / kLearningCols, cell_h = (height - top) / kLearningRows;
  auto cell = [&](int r, int c) {
    return cv::Rect2d(c * cell_w, top + r * cell_h, cell_w, cell_h);
  };
  auto mark = [&](Panel& p) {
    if (cycles_to_converge) p.VLine(*cycles_to_converge, converge_color, style.thin_line_px, true);
  };
  // Every panel plots against the attempt, over all attempts.
  auto titles = [&](Panel& p, const std::string& title, const std::string& y_label) {
    p.SetTitle(title);
    p.SetXLabel("attempt");
    p.SetYLabel(y_label);
    p.IncludeX(attempt.front());
    p.IncludeX(attempt.back());
  };
  auto layout = [&](Panel& p) {
    p.Layout();
    mark(p);
  };

  // Completion rate.
  Panel pc(fig, cell(0, 0));
  titles(pc, "completion rate", "rate");
  pc.AddLegend({"moving mean of " + std::to_string(window), style.palette[0], LegendKind::kLine});
  const bool any_eval =
      std::any_of(eval.begin(), eval.end(), [](double v) { return std::isfinite(v); });
  if (any_eval) pc.AddLegend({"greedy evaluation", style.palette[1], LegendKind::kMarker});
  pc.SetYLimits(-kCompletionPad, 1 + kCompletionPad);
  layout(pc);
  pc.Line(attempt, rate, style.palette[0], style.line_width_px);
  pc.Markers(attempt, eval, style.palette[1], style.marker_radius_px);
  pc.Finish();

  // Points reached.
  Panel pr(fig, cell(0, 1));
  titles(pr, "gait points reached per attempt", "points");
  pr.AddLegend({"attempt", style.palette[0], LegendKind::kMarker});
  pr.AddLegend({"points per cycle", style.palette[1], LegendKind::kDashed});
  pr.IncludeY(0.0);
  pr.Include({}, reached);
  pr.IncludeY(train.back().points_per_cycle * (1 + kHeadroom));
  layout(pr);
  pr.HLine(train.back().points_per_cycle, style.palette[1], style.line_width_px, true);
  pr.Markers(attempt, reached, style.palette[0], style.marker_radius_px * kSmallMarkerFactor);
  pr.Finish();

  // Exploration.
  Panel pe(fig, cell(1, 0));
  titles(pe, "exploration rate", "epsilon");
  pe.IncludeY(0.0);
  pe.Include({}, epsilon);
  layout(pe);
  pe.Line(attempt, epsilon, style.palette[2], style.line_width_px);
  pe.Finish();

  // Loss.
  Panel pl(fig, cell(1, 1));
  titles(pl, "mean TD loss", "loss (log scale)");
  pl.SetLogY(true);
  pl.Include({}, loss);
  layout(pl);
  const bool any_loss =
      std::any_of(loss.begin(), loss.end(), [](double v) { return std::isfinite(v) && v > 0; });
  if (any_loss) {
    pl.Line(attempt, loss, style.palette[3], style.line_width_px);
  } else {
    pl.Annotate((pl.x_lo() + pl.x_hi()) / 2, std::sqrt(pl.y_lo() * pl.y_hi()), "no learning steps",
                detail::HAlign::kCenter, detail::VAlign::kCenter, style.foreground);
  }
  pl.Finish();

  detail::EnsureParentFolder(out_png);
  fig.Save(out_png);
}

void DrawRunFigures(const std::string& run_dir, double control_period_s,
                    const RunFigureOptions& options) {
  base::Check(options, "render");
  const PlotStyle& style = options.style;
  namespace fs = std::filesystem;
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(run_dir + ": not a run folder");
  const std::vector<EvalStep> eval = ReadEvalCsv((dir / "eval.csv").string());
  const std::vector<GaitPoint> gait = ReadGaitCsv((dir / "gait.csv").string());
  if (eval.empty()) throw std::runtime_error((dir / "eval.csv").string() + ": no data rows");
  const fs::path figures = dir / "figures";

  std::string torque_title = "Motor torques";
  std::optional<RunSummary> summary;
  if (fs::exists(dir / "summary.json")) summary = ReadSummaryJson((dir / "summary.json").string());
  if (summary && !summary->name.empty()) torque_title += ": " + summary->name;

  DrawTrajectory(eval, gait, (figures / "trajectory.png").string(), style);
  DrawTorque(eval, (figures / "torque.png").string(), torque_title, style);
  if (fs::exists(dir / "train.csv")) {
    if (!summary)
      throw std::runtime_error((dir / "summary.json").string() + ": cannot open the file");
    const std::vector<TrainAttempt> train = ReadTrainCsv((dir / "train.csv").string());
    if (train.empty()) throw std::runtime_error((dir / "train.csv").string() + ": no data rows");
    DrawLearningCurve(train, summary->cycles_to_converge, options.learning_window,
                      (figures / "learning_curve.png").string(), style);
  }
  if (options.video) {
    WriteRolloutVideo(eval, gait, (figures / "rollout.mp4").string(), options.video_every_n_steps,
                      control_period_s, style);
  }
}

}  // namespace render
