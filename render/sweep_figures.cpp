#include "render/sweep_figures.h"

// Figures across seeds: learning curves with the interval of their mean, the performance profile.

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "render/canvas.h"
#include "render/figure_common.h"
#include "render/text.h"

namespace render {

using detail::Box;
using detail::EscapeMarkup;
using detail::Figure;
using detail::kPtPerMm;
using detail::LegendEntry;
using detail::LegendKind;
using detail::Panel;

namespace {

constexpr int kGridPoints = 200;       // points along a sweep curve's step axis
constexpr double kBandOpacity = 0.25;  // the interval band's fill
constexpr double kRatePad = 0.03;      // rate axes [−pad, 1 + pad]: 0 and 1 stay visible
constexpr double kStepsPerThousand = 1000.0;
constexpr double kSweepRows = 0.8;    // each sweep panel, in panel heights
constexpr double kProfileRows = 1.5;  // the profile's panel, in panel heights
// Student's t at 0.975 for 1 … 30 degrees of freedom; beyond, the normal's 1.96 is within 2 %.
constexpr std::array<double, 30> kT975{12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                       2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                       2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                       2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
constexpr double kNormal975 = 1.96;

double T975(int dof) {
  return dof >= 1 && dof <= static_cast<int>(kT975.size()) ? kT975[dof - 1] : kNormal975;
}

// y(x) of a polyline through the finite points (x increasing), linear between, NaN outside.
class Interpolant {
 public:
  Interpolant(const std::vector<double>& x, const std::vector<double>& y) {
    for (size_t i = 0; i < x.size(); ++i) {
      if (std::isfinite(x[i]) && std::isfinite(y[i])) {
        x_.push_back(x[i]);
        y_.push_back(y[i]);
      }
    }
  }
  double operator()(double x) const {
    if (x_.empty() || x < x_.front() || x > x_.back()) return kNaN;
    const size_t i = std::upper_bound(x_.begin(), x_.end(), x) - x_.begin();
    if (i == x_.size()) return y_.back();
    if (i == 0) return y_.front();
    const double f = x_[i] > x_[i - 1] ? (x - x_[i - 1]) / (x_[i] - x_[i - 1]) : 0.0;
    return y_[i - 1] + f * (y_[i] - y_[i - 1]);
  }

 private:
  std::vector<double> x_, y_;
};

// What a sweep panel plots of one seed's log, by attempt.
enum class Series { kTrainingCompletion, kEvalCompletion, kEvalRms };

std::vector<double> SeriesOf(const std::vector<TrainAttempt>& train, Series s, int window) {
  std::vector<double> v;
  for (const TrainAttempt& a : train) {
    switch (s) {
      case Series::kTrainingCompletion:
        v.push_back(a.completed ? 1.0 : 0.0);
        break;
      case Series::kEvalCompletion:
        v.push_back(a.eval_completion);
        break;
      case Series::kEvalRms:
        v.push_back(a.eval_rms_mm);
        break;
    }
  }
  return s == Series::kTrainingCompletion ? detail::MovingMean(v, window) : v;
}

// A condition's mean and interval of series s on a grid of environment steps (thousands).
struct Curve {
  std::vector<double> steps_k, mean, lo, hi;
  int seeds = 0;
};
Curve CurveOf(const SweepCondition& c, Series s, int window) {
  double first = 0, last = std::numeric_limits<double>::infinity();
  std::vector<Interpolant> seeds;
  for (const auto& train : c.seeds) {
    std::vector<double> x;
    for (const TrainAttempt& a : train) x.push_back(a.total_steps / kStepsPerThousand);
    first = std::max(first, x.front());
    last = std::min(last, x.back());
    seeds.emplace_back(x, SeriesOf(train, s, window));
  }
  Curve curve;
  curve.seeds = static_cast<int>(c.seeds.size());
  for (int i = 0; i < kGridPoints && first <= last; ++i) {
    const double x = first + (last - first) * i / (kGridPoints - 1);
    std::vector<double> values;
    for (const Interpolant& f : seeds) values.push_back(f(x));
    const MeanInterval m = MeanWithInterval(values);
    curve.steps_k.push_back(x);
    curve.mean.push_back(m.mean);
    curve.lo.push_back(m.lo);
    curve.hi.push_back(m.hi);
  }
  return curve;
}

}  // namespace

MeanInterval MeanWithInterval(const std::vector<double>& values) {
  MeanInterval m;
  double sum = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    sum += v;
    ++m.n;
  }
  if (m.n == 0) return m;
  m.mean = sum / m.n;
  if (m.n < 2) return m;
  double ss = 0;
  for (double v : values) {
    if (std::isfinite(v)) ss += (v - m.mean) * (v - m.mean);
  }
  const double half = T975(m.n - 1) * std::sqrt(ss / (m.n - 1) / m.n);
  m.lo = m.mean - half;
  m.hi = m.mean + half;
  return m;
}

double ShareAtLeast(const std::vector<double>& values, double c) {
  int n = 0, at_least = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++n;
    at_least += v >= c ? 1 : 0;
  }
  return n > 0 ? double(at_least) / n : kNaN;
}

void DrawSweepLearningCurves(const std::vector<SweepCondition>& conditions, int window,
                             const std::string& out, const PlotStyle& style) {
  if (conditions.empty()) throw std::invalid_argument(out + ": no sweep conditions to draw");
  if (window < 1) throw std::invalid_argument(out + ": learning window must be at least 1");
  for (const auto& c : conditions) {
    if (c.seeds.empty())
      throw std::invalid_argument(out + ": condition '" + c.label + "' has no seed");
    for (const auto& train : c.seeds) {
      if (train.empty()) {
        throw std::invalid_argument(out + ": a seed of '" + c.label + "' has no attempt");
      }
    }
  }
  base::Check(style, "render");

  bool any_rms = false;
  for (const auto& c : conditions) {
    for (const auto& train : c.seeds) {
      for (const auto& a : train) any_rms = any_rms || std::isfinite(a.eval_rms_mm);
    }
  }
  std::vector<Series> kinds{Series::kTrainingCompletion, Series::kEvalCompletion};
  if (any_rms) kinds.push_back(Series::kEvalRms);

  int min_seeds = 1 << 30, max_seeds = 0;
  std::vector<LegendEntry> legend;
  for (size_t i = 0; i < conditions.size(); ++i) {
    const int n = static_cast<int>(conditions[i].seeds.size());
    min_seeds = std::min(min_seeds, n);
    max_seeds = std::max(max_seeds, n);
    legend.push_back({EscapeMarkup(conditions[i].label) + " (n = " + std::to_string(n) + ")",
                      style.palette[i % style.palette.size()], LegendKind::kLine});
  }
  if (max_seeds > 1) {
    legend.push_back(
        {"95 % interval of the mean", style.foreground, LegendKind::kPatch, 1.0, kBandOpacity});
  }
  const std::string seeds = min_seeds == max_seeds
                                ? std::to_string(min_seeds)
                                : std::to_string(min_seeds) + "\u2013" + std::to_string(max_seeds);
  const std::string title = "Learning curves: mean of " + seeds + " seeds";

  const double width = style.width_mm * kPtPerMm;
  const double row_h = style.panel_height_mm * kPtPerMm * kSweepRows;
  const double header = detail::HeaderHeight(style, title, legend, width);
  const double axis_h = detail::XAxisTextHeight(style);
  Figure fig(width, header + kinds.size() * row_h + axis_h, style);
  detail::DrawHeader(fig, title, legend);

  std::vector<std::unique_ptr<Panel>> panels;
  std::vector<std::vector<Curve>> curves(kinds.size());
  for (size_t k = 0; k < kinds.size(); ++k) {
    const bool last = k + 1 == kinds.size();
    Panel& p = *panels.emplace_back(std::make_unique<Panel>(
        fig, Box{0, header + k * row_h, width, row_h + (last ? axis_h : 0)}));
    p.SetShowXTickLabels(last);
    if (last) p.SetXLabel("environment steps (thousands)");
    switch (kinds[k]) {
      case Series::kTrainingCompletion:
        p.SetTitle("training completion, last " + std::to_string(window) + " attempts");
        p.SetYLabel("rate");
        p.SetYLimits(-kRatePad, 1 + kRatePad);
        break;
      case Series::kEvalCompletion:
        p.SetTitle("greedy evaluation: completion");
        p.SetYLabel("rate");
        p.SetYLimits(-kRatePad, 1 + kRatePad);
        break;
      case Series::kEvalRms:
        p.SetTitle("greedy evaluation: tracking");
        p.SetYLabel("rms (mm)");
        p.IncludeY(0.0);
        break;
    }
    double steps_end = 0;
    for (const auto& c : conditions) {
      Curve curve = CurveOf(c, kinds[k], window);
      p.Include({}, curve.mean);
      if (!curve.steps_k.empty()) steps_end = std::max(steps_end, curve.steps_k.back());
      if (kinds[k] == Series::kEvalRms) p.Include({}, curve.hi);
      curves[k].push_back(std::move(curve));
    }
    // The step axis ends where the longest curve does: rounding out to a tick wastes width.
    p.SetXLimits(0.0, steps_end > 0 ? steps_end : 1.0);
  }
  std::vector<Panel*> column;
  for (auto& p : panels) column.push_back(p.get());
  detail::AlignPlots(column);
  for (size_t k = 0; k < kinds.size(); ++k) {
    Panel& p = *panels[k];
    p.Layout();
    for (size_t i = 0; i < conditions.size(); ++i) {
      const Rgb colour = style.palette[i % style.palette.size()];
      const Curve& c = curves[k][i];
      std::vector<double> lo = c.lo, hi = c.hi;
      if (kinds[k] != Series::kEvalRms) {
        // A rate's interval is drawn within the rates there are.
        for (double& v : lo) v = std::max(v, 0.0);
        for (double& v : hi) v = std::min(v, 1.0);
      }
      p.Band(c.steps_k, lo, hi, colour, kBandOpacity);
      p.Line(c.steps_k, c.mean, colour, style.line_width_pt);
    }
    p.Finish();
  }
  fig.Save(out);
}

void DrawPerformanceProfile(const std::vector<ProfileSeries>& series, const std::string& out,
                            double target, const PlotStyle& style) {
  if (series.empty()) throw std::invalid_argument(out + ": no series to draw");
  for (const auto& s : series) {
    for (double c : s.completions) {
      if (std::isfinite(c) && (c < 0 || c > 1)) {
        throw std::invalid_argument(out + ": '" + s.label + "' has a completion of " +
                                    std::to_string(c) + ", expected one in [0, 1]");
      }
    }
  }
  base::Check(style, "render");
  std::vector<LegendEntry> legend;
  for (size_t i = 0; i < series.size(); ++i) {
    int n = 0;
    for (double c : series[i].completions) n += std::isfinite(c) ? 1 : 0;
    legend.push_back({EscapeMarkup(series[i].label) + " (" + std::to_string(n) + " runs)",
                      style.palette[i % style.palette.size()], LegendKind::kLine});
  }
  if (std::isfinite(target)) {
    char text[64];
    std::snprintf(text, sizeof text, "target %g", target);
    legend.push_back({text, style.foreground, LegendKind::kDashed});
  }
  const std::string title = "Performance profile: completion of every run";
  detail::HeadedPanelFigure figure(style, title, legend, kProfileRows);
  Figure& fig = figure.fig;
  Panel& p = figure.panel;
  p.SetXLabel("completion level $c$");
  p.SetYLabel("share of runs with completion \u2265 $c$");
  p.SetXLimits(-kRatePad, 1 + kRatePad);
  p.SetYLimits(-kRatePad, 1 + kRatePad);
  p.Layout();
  if (std::isfinite(target)) p.VLine(target, style.foreground, style.thin_line_pt, true);
  for (size_t i = 0; i < series.size(); ++i) {
    std::vector<double> c;
    for (double v : series[i].completions) {
      if (std::isfinite(v)) c.push_back(v);
    }
    if (c.empty()) continue;
    std::sort(c.begin(), c.end());
    // A step down at each distinct completion: the share at least c holds until c passes a run.
    std::vector<double> x{0.0}, y{1.0};
    double share = 1.0;
    for (size_t j = 0; j < c.size();) {
      size_t k = j;
      while (k < c.size() && c[k] == c[j]) ++k;
      x.push_back(c[j]);
      y.push_back(share);
      share = double(c.size() - k) / c.size();
      if (c[j] < 1.0) {
        x.push_back(c[j]);
        y.push_back(share);
      }
      j = k;
    }
    if (c.back() < 1.0) {
      x.push_back(1.0);
      y.push_back(0.0);
    }
    p.Line(x, y, style.palette[i % style.palette.size()], style.line_width_pt);
  }
  p.Finish();
  fig.Save(out);
}

}  // namespace render
