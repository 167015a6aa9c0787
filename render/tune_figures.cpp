#include "render/tune_figures.h"

// A tuning study's optimisation history (its parameter importance is a bar chart:
// compare_figures.h's DrawGroupedBars).

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/canvas.h"
#include "render/figure_common.h"

namespace render {

using detail::Figure;
using detail::kPtPerMm;
using detail::LegendEntry;
using detail::LegendKind;
using detail::Panel;

namespace {
constexpr double kHistoryRows = 1.5;  // the history's panel, in panel heights
constexpr double kMinTrialSpan = 5.0;
}  // namespace

void DrawOptimizationHistory(const std::vector<TrialPoint>& trials, bool maximize,
                             const std::string& y_label, const std::string& out,
                             const PlotStyle& style) {
  std::vector<double> done_x, done_y, pruned_x, pruned_y, best_x, best_y;
  double best = kNaN;
  for (const TrialPoint& t : trials) {
    if (!std::isfinite(t.value)) continue;
    (t.pruned ? pruned_x : done_x).push_back(t.number);
    (t.pruned ? pruned_y : done_y).push_back(t.value);
    if (t.pruned) continue;
    if (std::isnan(best) || (maximize ? t.value > best : t.value < best)) {
      // A step: the best so far holds until this trial beats it.
      if (!best_x.empty()) {
        best_x.push_back(t.number);
        best_y.push_back(best);
      }
      best = t.value;
      best_x.push_back(t.number);
      best_y.push_back(best);
    }
  }
  if (done_x.empty() && pruned_x.empty()) {
    throw std::invalid_argument(out + ": no trial with a finite value to draw");
  }
  base::Check(style, "render");
  if (!best_x.empty()) {
    double last = best_x.back();
    for (const TrialPoint& t : trials) last = std::max(last, double(t.number));
    best_x.push_back(last);
    best_y.push_back(best);
  }
  const Rgb done_colour = style.palette[0];
  const Rgb pruned_colour = style.palette[1 % style.palette.size()];
  // The legend's markers as the plot draws them: completed filled, pruned open, at 1.5 × radius.
  constexpr double kMarkerScale = 1.5;
  std::vector<LegendEntry> legend{
      {"completed (" + std::to_string(done_x.size()) + ")", done_colour, LegendKind::kMarker,
       kMarkerScale},
      {"pruned (" + std::to_string(pruned_x.size()) + "), at its last evaluation", pruned_colour,
       LegendKind::kOpenMarker, kMarkerScale},
      {"best so far", style.foreground, LegendKind::kLine}};
  const std::string title = "Optimisation history";
  detail::HeadedPanelFigure figure(style, title, legend, kHistoryRows);
  Figure& fig = figure.fig;
  Panel& p = figure.panel;
  p.SetXLabel("trial");
  p.SetYLabel(y_label);
  p.Include(done_x, done_y);
  p.Include(pruned_x, pruned_y);
  // Trials are whole numbers: an axis of at least kMinTrialSpan has whole ticks.
  p.IncludeX(0.0);
  p.IncludeX(std::max(best_x.empty() ? 0.0 : best_x.back(), kMinTrialSpan));
  p.Layout();
  p.Line(best_x, best_y, style.foreground, style.line_width_pt);
  p.Markers(pruned_x, pruned_y, pruned_colour, style.marker_radius_pt * kMarkerScale, false);
  p.Markers(done_x, done_y, done_colour, style.marker_radius_pt * kMarkerScale, true);
  p.Finish();
  fig.Save(out);
}

}  // namespace render
