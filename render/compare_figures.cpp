#include "render/compare_figures.h"

// Figures across runs: torque comparison, grouped bars, tables, and the gait figure.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "render/canvas.h"
#include "render/figure_common.h"
#include "render/sweep_figures.h"
#include "render/text.h"

namespace render {

using detail::EscapeMarkup;
using detail::Figure;
using detail::HAlign;
using detail::kMmPerM;
using detail::kPtPerMm;
using detail::LegendEntry;
using detail::LegendKind;
using detail::Mix;
using detail::Panel;
using detail::TextRole;
using detail::VAlign;

namespace {

constexpr double kComparisonPanelFactor = 0.8;  // height of each stacked panel, in panel heights
constexpr double kComparisonDiffFactor = 0.6;   // height of each run's difference panel, likewise
constexpr double kGroupWidth = 0.8;             // share of a group's slot the bars fill
constexpr double kMaxBarWidth = 0.4;       // one bar alone would fill its slot: at most this share
constexpr double kSeedSpread = 0.6;        // share of a bar's width the seed dots spread over
constexpr double kSeedDotDarken = 0.55;    // seed dot colour: the bar colour toward black
constexpr double kCapFactor = 2.0;         // error bar half cap, in marker radii
constexpr double kBarsHeightFactor = 1.5;  // bar chart height, in panel heights
constexpr double kBarsWidthPerGroupMm = 30.0;  // bar chart width per group at the least, mm
constexpr double kRowShadeAlpha = 0.35;        // alternating table row shade: grid colour share
constexpr double kCellPadFactor = 1.5;         // table cell padding, in paddings
constexpr double kGaitsHeightFactor = 1.4;     // gait figure height, in panel heights
constexpr double kOverlapWiden = 1.5;          // extra line width per later gait, in line widths
constexpr Rgb kBlack{0, 0, 0};

bool IsMissing(const std::string& s) {
  return s == "n/a" || s == "-" || s == "\u2014" || s == "nan" || s == "null";
}

bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  if (s == "nan" || s == "-nan" || s == "NaN" || s == "inf" || s == "-inf") return true;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  // Trailing units or percent signs still read as numbers for alignment ("12.5 %").
  return end != s.c_str() && (*end == '\0' || *end == ' ' || *end == '%');
}

}  // namespace

void DrawTorqueComparison(const std::vector<std::string>& run_dirs,
                          const std::vector<std::string>& labels, const std::string& out_png,
                          const std::array<double, 3>& limit_nm, const PlotStyle& style) {
  if (run_dirs.size() != labels.size()) {
    throw std::invalid_argument(out_png + ": " + std::to_string(run_dirs.size()) + " runs but " +
                                std::to_string(labels.size()) + " labels");
  }
  if (run_dirs.empty()) throw std::invalid_argument(out_png + ": no runs to compare");
  base::Check(style, "render");
  std::vector<std::vector<EvalStep>> runs;
  for (const std::string& dir : run_dirs) {
    const std::string path = (std::filesystem::path(dir) / "eval.csv").string();
    runs.push_back(ReadEvalCsv(path));
    if (runs.back().empty()) throw std::runtime_error(path + ": no data rows");
  }

  // One time and one torque scale for all panels.
  double t_lo = 1e300, t_hi = -1e300;
  std::vector<const std::vector<EvalStep>*> all;
  for (const auto& eval : runs) {
    all.push_back(&eval);
    t_lo = std::min(t_lo, eval.front().t_s);
    t_hi = std::max(t_hi, detail::PhaseSpans(eval).back().first.second);
  }
  if (!(t_lo < t_hi)) t_hi = t_lo + 1;
  const detail::TorqueAxis axis = detail::FitTorqueAxis(all, limit_nm);
  const auto [d_lo, d_hi] = detail::FitDifferenceAxis(all);

  const double width = style.width_mm * kPtPerMm;
  const double panel_h = style.panel_height_mm * kPtPerMm * kComparisonPanelFactor;
  const double diff_h = style.panel_height_mm * kPtPerMm * kComparisonDiffFactor;
  // The limit is the motors', the same for every run: the figure's title names it.
  const std::string limit = detail::LimitText(limit_nm);
  const std::string title =
      "Motor torques compared" + (limit.empty()       ? ""
                                  : axis.limits_shown ? ", " + limit
                                                      : " (" + limit + ", beyond the axis)");
  auto legend = detail::TorqueLegend(style, axis.limits_shown);
  for (const auto& e : detail::DifferenceLegend(style)) legend.push_back(e);
  const double top = detail::HeaderHeight(style, title, legend, width);
  // The last panel also holds the time axis's labels: its plot is as tall as the others'.
  const double axis_h = detail::XAxisTextHeight(style);
  Figure fig(width, top + (panel_h + diff_h) * runs.size() + axis_h, style);
  detail::DrawHeader(fig, title, legend);
  // Each run: its torques, then the differences |τi| − |τj| the torque term acts on; every run on
  // the same two scales.
  std::vector<std::unique_ptr<Panel>> panels;
  for (size_t r = 0; r < runs.size(); ++r) {
    const bool last = r + 1 == runs.size();
    const double y = top + r * (panel_h + diff_h);
    Panel& p =
        *panels.emplace_back(std::make_unique<Panel>(fig, detail::Box{0, y, width, panel_h}));
    p.SetTitle(EscapeMarkup(labels[r]));
    p.SetYLabel("torque (N\u00B7m)");
    p.SetShowXTickLabels(false);
    // Time axes end where the data ends; nice ticks inside.
    p.SetXLimits(detail::TimeAxisStart(t_lo, t_hi), t_hi);
    p.SetYLimits(axis.lo, axis.hi);
    Panel& d = *panels.emplace_back(std::make_unique<Panel>(
        fig, detail::Box{0, y + panel_h, width, diff_h + (last ? axis_h : 0)}));
    d.SetYLabel("$|\u03C4_i| \u2212 |\u03C4_j|$ (N\u00B7m)");
    d.SetShowXTickLabels(last);
    if (last) d.SetXLabel("time (s)");
    d.SetXLimits(detail::TimeAxisStart(t_lo, t_hi), t_hi);
    d.SetYLimits(d_lo, d_hi);
  }
  std::vector<Panel*> column;
  for (auto& p : panels) column.push_back(p.get());
  detail::AlignPlots(column);
  for (size_t r = 0; r < runs.size(); ++r) {
    Panel& p = *panels[2 * r];
    p.Layout();
    detail::DrawTorquePanel(p, runs[r], style, limit_nm, axis.limits_shown);
    p.Finish();
    Panel& d = *panels[2 * r + 1];
    d.Layout();
    detail::DrawDifferencePanel(d, runs[r], style);
    d.Finish();
  }
  fig.Save(out_png);
}

void DrawGroupedBars(const GroupedBars& bars, const std::string& out_png, const PlotStyle& style) {
  if (bars.groups.empty() || bars.series.empty()) {
    throw std::invalid_argument(out_png + ": a bar chart needs at least one group and one series");
  }
  if (bars.values.size() != bars.groups.size()) {
    throw std::invalid_argument(out_png + ": values has " + std::to_string(bars.values.size()) +
                                " groups, expected " + std::to_string(bars.groups.size()));
  }
  for (size_t g = 0; g < bars.values.size(); ++g) {
    if (bars.values[g].size() != bars.series.size()) {
      throw std::invalid_argument(out_png + ": values[" + std::to_string(g) + "] has " +
                                  std::to_string(bars.values[g].size()) + " series, expected " +
                                  std::to_string(bars.series.size()));
    }
  }
  base::Check(style, "render");

  struct Stat {
    MeanInterval interval;
    std::vector<double> seeds;
  };
  std::vector<std::vector<Stat>> stats(bars.groups.size(), std::vector<Stat>(bars.series.size()));
  for (size_t g = 0; g < bars.groups.size(); ++g) {
    for (size_t s = 0; s < bars.series.size(); ++s) {
      Stat& st = stats[g][s];
      for (double v : bars.values[g][s]) {
        if (std::isfinite(v)) st.seeds.push_back(v);
      }
      // The seeds are a sample of the runs one could make: the interval is their mean's.
      st.interval = MeanWithInterval(st.seeds);
    }
  }

  // Each group at least kBarsWidthPerGroupMm, and as wide as its label (a tuning study's keys are
  // long) with the y axis beside them.
  std::vector<std::string> groups;
  for (const auto& g : bars.groups) groups.push_back(EscapeMarkup(g));
  double label_pt = 0.0;
  for (const auto& g : groups) {
    label_pt =
        std::max(label_pt, MeasureText(style, g, TextRole::kBody).width + 2 * style.padding_pt);
  }
  const double y_axis_pt = MeasureText(style, "\u22120.00", TextRole::kBody).width +
                           MeasureText(style, EscapeMarkup(bars.y_label), TextRole::kLabel).height +
                           4 * style.padding_pt;
  const double n = static_cast<double>(groups.size());
  const double width = std::max(
      {style.width_mm * kPtPerMm, kBarsWidthPerGroupMm * kPtPerMm * n, label_pt * n + y_axis_pt});
  const double height = style.panel_height_mm * kPtPerMm * kBarsHeightFactor;
  Figure fig(width, height, style);
  Panel p(fig, {0, 0, width, height});
  p.SetTitle(EscapeMarkup(bars.title));
  p.SetXLabel(EscapeMarkup(bars.x_label));
  p.SetYLabel(EscapeMarkup(bars.y_label));
  p.SetCategories(groups);
  for (size_t s = 0; s < bars.series.size(); ++s) {
    p.AddLegend({EscapeMarkup(bars.series[s]), style.palette[s % style.palette.size()],
                 LegendKind::kPatch});
  }
  if (bars.per_seed) {
    p.AddLegend({"seed", style.foreground, LegendKind::kMarker});
    p.AddLegend({"mean, 95 % interval (n \u2265 2)", style.foreground, LegendKind::kLine});
  }
  p.IncludeY(0.0);
  for (const auto& group : stats) {
    for (const Stat& st : group) {
      for (double v : st.seeds) p.IncludeY(v);
      if (st.seeds.size() > 1) {
        p.IncludeY(st.interval.lo);
        p.IncludeY(st.interval.hi);
      }
    }
  }
  bool any_value = false;
  for (const auto& group : stats) {
    for (const Stat& st : group) any_value = any_value || !st.seeds.empty();
  }
  if (!any_value) p.SetYLimits(0.0, 1.0);
  p.Layout();
  if (!any_value) {
    p.Annotate((p.x_lo() + p.x_hi()) / 2, 0.5, "no values (every run missing or NaN)",
               HAlign::kCenter, VAlign::kCenter, style.foreground);
  }
  const double bar_w = std::min(kMaxBarWidth, kGroupWidth / bars.series.size());
  for (size_t g = 0; g < bars.groups.size(); ++g) {
    for (size_t s = 0; s < bars.series.size(); ++s) {
      const Stat& st = stats[g][s];
      if (st.seeds.empty()) continue;
      const Rgb color = style.palette[s % style.palette.size()];
      const double x = g + (s - (bars.series.size() - 1) / 2.0) * bar_w;
      p.Rect(x - bar_w / 2, 0.0, x + bar_w / 2, st.interval.mean, color, style.foreground,
             style.thin_line_pt);
      // One seed has no spread to show.
      if (st.seeds.size() > 1) {
        p.ErrorBar(x, st.interval.lo, st.interval.hi, style.foreground, style.thin_line_pt * 2,
                   style.marker_radius_pt * kCapFactor);
      }
      if (!bars.per_seed) continue;
      std::vector<double> dx, dy;
      for (size_t k = 0; k < st.seeds.size(); ++k) {
        const double spread = bar_w * kSeedSpread;
        const double f = st.seeds.size() > 1 ? double(k) / (st.seeds.size() - 1) - 0.5 : 0.0;
        dx.push_back(x + f * spread);
        dy.push_back(st.seeds[k]);
      }
      // A background halo keeps a dot readable over the bar, the error bar and other dots.
      p.Markers(dx, dy, style.background, style.marker_radius_pt + style.thin_line_pt);
      p.Markers(dx, dy, Mix(color, kBlack, 1 - kSeedDotDarken), style.marker_radius_pt);
    }
  }
  p.HLine(0.0, style.foreground, style.thin_line_pt);
  p.Finish();
  fig.Save(out_png);
}

void DrawTable(const Table& table, const std::string& out_png, const PlotStyle& style) {
  for (size_t r = 0; r < table.rows.size(); ++r) {
    if (table.rows[r].size() > table.header.size()) {
      throw std::invalid_argument(out_png + ": table row " + std::to_string(r + 1) + " has " +
                                  std::to_string(table.rows[r].size()) + " cells, the header has " +
                                  std::to_string(table.header.size()));
    }
  }
  if (table.header.empty()) throw std::invalid_argument(out_png + ": a table needs a header row");
  base::Check(style, "render");
  auto size = [&](const std::string& text, TextRole role) {
    return detail::MeasureText(style, EscapeMarkup(text), role);
  };
  const double cell_pad = style.padding_pt * kCellPadFactor;
  const size_t cols = table.header.size();
  std::vector<double> col_w(cols, 0);
  for (size_t c = 0; c < cols; ++c) {
    col_w[c] = size(table.header[c], TextRole::kLabel).width;
    for (const auto& row : table.rows) {
      if (c < row.size()) col_w[c] = std::max(col_w[c], size(row[c], TextRole::kBody).width);
    }
    col_w[c] += 2 * cell_pad;
  }
  const double header_h = size("Ag", TextRole::kLabel).height + 2 * cell_pad;
  const double row_h = size("Ag", TextRole::kBody).height + 2 * cell_pad;
  const double title_h =
      table.title.empty() ? 0 : size(table.title, TextRole::kTitle).height + 2 * style.padding_pt;
  const double table_w = std::accumulate(col_w.begin(), col_w.end(), 0.0);
  const double width =
      std::max(table_w, size(table.title, TextRole::kTitle).width) + 2 * style.padding_pt;
  const double height = title_h + header_h + row_h * table.rows.size() + 2 * style.padding_pt;
  Figure fig(width, height, style);
  if (!table.title.empty()) fig.DrawTitle(EscapeMarkup(table.title));

  const double x0 = (width - table_w) / 2;
  const double y0 = title_h + style.padding_pt;
  const Rgb shade = Mix(style.grid, style.background, kRowShadeAlpha);
  for (size_t r = 0; r < table.rows.size(); ++r) {
    if (r % 2 == 1) fig.FillRect({x0, y0 + header_h + r * row_h, table_w, row_h}, shade);
  }
  // A column of numbers (missing values such as "n/a" allowed) is right-aligned, its header too,
  // so that digits line up; any other column is left-aligned.
  std::vector<bool> numeric(cols, false);
  for (size_t c = 0; c < cols; ++c) {
    bool any = false, all = true;
    for (const auto& row : table.rows) {
      if (c >= row.size() || row[c].empty() || IsMissing(row[c])) continue;
      any = true;
      all = all && IsNumber(row[c]);
    }
    numeric[c] = any && all;
  }
  auto draw_row = [&](const std::vector<std::string>& cells, double y, double h, TextRole role) {
    double x = x0;
    for (size_t c = 0; c < cols; ++c) {
      const std::string text = c < cells.size() ? EscapeMarkup(cells[c]) : "";
      const bool right = numeric[c];
      const double tx = right ? x + col_w[c] - cell_pad : x + cell_pad;
      fig.DrawText(text, {tx, y + h / 2}, right ? HAlign::kRight : HAlign::kLeft, VAlign::kCenter,
                   role, style.foreground);
      x += col_w[c];
    }
  };
  draw_row(table.header, y0, header_h, TextRole::kLabel);
  for (size_t r = 0; r < table.rows.size(); ++r) {
    draw_row(table.rows[r], y0 + header_h + r * row_h, row_h, TextRole::kBody);
  }
  // Booktabs rules: heavy above and below, light under the header.
  const double thin = style.thin_line_pt;
  const double y_end = y0 + header_h + row_h * table.rows.size();
  fig.DrawLine({{x0, y0}, {x0 + table_w, y0}}, style.foreground, 2 * thin, false, true);
  fig.DrawLine({{x0, y0 + header_h}, {x0 + table_w, y0 + header_h}}, style.foreground, thin, false,
               true);
  fig.DrawLine({{x0, y_end}, {x0 + table_w, y_end}}, style.foreground, 2 * thin, false, true);
  fig.Save(out_png);
}

void DrawGaits(const std::vector<std::string>& gait_csvs, const std::vector<std::string>& labels,
               const std::string& out_png, const PlotStyle& style) {
  if (gait_csvs.size() != labels.size()) {
    throw std::invalid_argument(out_png + ": " + std::to_string(gait_csvs.size()) +
                                " gait files but " + std::to_string(labels.size()) + " labels");
  }
  if (gait_csvs.empty()) throw std::invalid_argument(out_png + ": no gait files to draw");
  base::Check(style, "render");
  std::vector<std::vector<GaitPoint>> gaits;
  for (const auto& path : gait_csvs) gaits.push_back(ReadGaitCsv(path));

  const double width = style.width_mm * kPtPerMm;
  const double height = style.panel_height_mm * kPtPerMm * kGaitsHeightFactor;
  Figure fig(width, height, style);
  std::vector<LegendEntry> legend;
  for (size_t i = 0; i < gaits.size(); ++i) {
    legend.push_back(
        {EscapeMarkup(labels[i]), style.palette[i % style.palette.size()], LegendKind::kLine});
  }
  legend.push_back({"ground", style.terrain, LegendKind::kLine});
  std::vector<RampShape> all;
  for (const auto& g : gaits) {
    for (const auto& p : g) all.push_back(p.ramp);
  }
  const auto ramps = detail::DistinctRamps(all);
  if (!ramps.empty()) legend.push_back({"ramp", detail::RampFill(style), LegendKind::kPatch});
  legend.push_back(
      {"stance point (filled) / swing point (open)", style.foreground, LegendKind::kMarker});
  const double top =
      detail::DrawHeader(fig, "Gait: target endpoint path in the rig frame W", legend);
  Panel p(fig, {0, top, width, height - top});
  p.SetXLabel("$x_W$ (mm)");
  p.SetYLabel("$y$ (mm)");
  p.SetEqualAspect(true);
  p.IncludeY(0.0);
  for (const auto& g : gaits) {
    for (const auto& pt : g) {
      p.IncludeX(pt.p_W.x * kMmPerM);
      p.IncludeY(pt.p_W.y * kMmPerM);
    }
  }
  for (const auto& r : ramps) detail::IncludeRamp(p, r, 0.0);
  p.Layout();
  for (const auto& r : ramps) detail::DrawRamp(p, r, 0.0, style);
  p.HLine(0.0, style.terrain, style.line_width_pt);
  for (size_t i = 0; i < gaits.size(); ++i) {
    const Rgb color = style.palette[i % style.palette.size()];
    for (const auto& [b, e] : detail::CycleRanges(gaits[i])) {
      std::vector<double> x, y, sx, sy, wx, wy;
      for (size_t j = b; j < e; ++j) {
        const GaitPoint& pt = gaits[i][j];
        x.push_back(pt.p_W.x * kMmPerM);
        y.push_back(pt.p_W.y * kMmPerM);
        (pt.stance ? sx : wx).push_back(x.back());
        (pt.stance ? sy : wy).push_back(y.back());
      }
      // Earlier gaits wider, so a later gait that runs on top of one leaves it visible as a band.
      const double widen = 1 + kOverlapWiden * (gaits.size() - 1 - i);
      p.Line(x, y, color, style.line_width_pt * widen);
      p.Markers(sx, sy, color, style.marker_radius_pt);
      p.Markers(wx, wy, style.background, style.marker_radius_pt);
      p.Markers(wx, wy, color, style.marker_radius_pt, /*filled=*/false);
    }
  }
  p.Finish();
  fig.Save(out_png);
}

}  // namespace render
