// The plot canvas: ticks are 1-2-5 numbers that cover the data, the data→page mapping is exact
// (a drawn line lands on the pixels it predicts), degenerate data still draws axes, and text stays
// on the page.

#include "render/canvas.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace render::detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One pixel a point, PNG only: page coordinates are pixel coordinates.
PlotStyle Exact() {
  PlotStyle s;
  s.format = {"png"};
  s.dpi = kPtPerInch;
  return s;
}

Rgb PixelAt(RasterSurface& r, int x, int y) {
  const std::uint8_t* p = r.bgrx() + static_cast<size_t>(y) * r.stride_bytes() + 4 * x;
  return {p[2], p[1], p[0]};
}

bool IsColour(RasterSurface& r, int x, int y, Rgb c, int tol = 0) {
  const Rgb p = PixelAt(r, x, y);
  return std::abs(p.r - c.r) <= tol && std::abs(p.g - c.g) <= tol && std::abs(p.b - c.b) <= tol;
}

// The mantissa of a 1-2-5 step.
double Mantissa(double step) {
  return step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
}

TEST(Ticks, NiceStepIsTheSmallestOneTwoFiveAbove) {
  EXPECT_DOUBLE_EQ(NiceStep(1.0), 1.0);
  EXPECT_DOUBLE_EQ(NiceStep(1.1), 2.0);
  EXPECT_DOUBLE_EQ(NiceStep(0.3), 0.5);
  EXPECT_DOUBLE_EQ(NiceStep(7.0), 10.0);
  EXPECT_DOUBLE_EQ(NiceStep(0.021), 0.05);
  EXPECT_DOUBLE_EQ(NiceStep(4000.0), 5000.0);
}

TEST(Ticks, CoverTheDataOnOneTwoFiveSteps) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> exponent(-4, 4), u(-1, 1);
  for (int trial = 0; trial < 500; ++trial) {
    const double scale = std::pow(10.0, exponent(rng));
    double lo = u(rng) * scale, hi = u(rng) * scale;
    if (lo > hi) std::swap(lo, hi);
    if (hi - lo < 1e-9 * scale) continue;
    const int target = 2 + trial % 9;
    const Ticks t = NiceTicks(lo, hi, target);
    ASSERT_GE(t.values.size(), 2u);
    EXPECT_LE(t.values.front(), lo + 1e-12 * scale) << lo << " " << hi;
    EXPECT_GE(t.values.back(), hi - 1e-12 * scale) << lo << " " << hi;
    const double m = Mantissa(t.step);
    EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9) << m;
    // Ticks are whole multiples of the step, equally spaced.
    for (size_t i = 0; i < t.values.size(); ++i) {
      EXPECT_NEAR(t.values[i] / t.step, std::round(t.values[i] / t.step), 1e-6);
      if (i > 0) {
        EXPECT_NEAR(t.values[i] - t.values[i - 1], t.step, 1e-9 * t.step);
      }
    }
    // Not far from the number of intervals asked for: a 1-2-5 step is at most 2.5× the raw step.
    const double intervals = t.values.size() - 1;
    EXPECT_LE(intervals, target + 2);
    EXPECT_GE(intervals, target / 2.5 - 1);
  }
}

TEST(Ticks, LabelsNeedNoMoreDigitsThanTheStep) {
  const Ticks t = NiceTicks(0.0, 1.0, 5);
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  EXPECT_EQ(t.decimals, 1);
  EXPECT_EQ(FormatTick(t.values[1], t.decimals), "0.2");
  EXPECT_EQ(FormatTick(-0.0001, 2), "0.00");    // no "-0.00"
  EXPECT_EQ(FormatTick(-1.5, 1), "\u22121.5");  // a minus sign, not a hyphen
}

TEST(Ticks, LogTicksAreDecadesCoveringTheData) {
  const Ticks t = LogTicks(0.003, 45.0);
  ASSERT_FALSE(t.values.empty());
  EXPECT_DOUBLE_EQ(t.values.front(), 0.001);
  EXPECT_DOUBLE_EQ(t.values.back(), 100.0);
  for (size_t i = 1; i < t.values.size(); ++i) EXPECT_NEAR(t.values[i] / t.values[i - 1], 10, 1e-9);
  EXPECT_EQ(FormatLogTick(0.001), "0.001");
  EXPECT_EQ(FormatLogTick(1e-5), "$10^{\u22125}$");  // 10 with a superscript −5
  EXPECT_EQ(PlainText(FormatLogTick(2e5)), "2\u00D7105");
  // Less than two decades: 1-2-5 multiples too.
  const Ticks fine = LogTicks(1.5, 40);
  EXPECT_GT(fine.values.size(), 3u);
}

TEST(Mapping, LimitsLandOnThePlotEdgesAndLinearlyBetween) {
  Figure fig(400, 300, Exact());
  Panel p(fig, {0, 0, 400, 300});
  p.SetXLimits(-2, 6);
  p.SetYLimits(10, 30);
  p.Layout();
  const Box r = p.plot_rect();
  EXPECT_NEAR(p.ToPoint(-2, 10).x, r.x, 1e-9);
  EXPECT_NEAR(p.ToPoint(-2, 10).y, r.bottom(), 1e-9);
  EXPECT_NEAR(p.ToPoint(6, 30).x, r.right(), 1e-9);
  EXPECT_NEAR(p.ToPoint(6, 30).y, r.y, 1e-9);
  EXPECT_NEAR(p.ToPoint(2, 20).x, r.x + r.width / 2, 1e-9);
  EXPECT_NEAR(p.ToPoint(2, 20).y, r.y + r.height / 2, 1e-9);
}

TEST(Mapping, AHorizontalLineLandsOnThePredictedRow) {
  const PlotStyle style = Exact();
  Figure fig(400, 300, style);
  Panel p(fig, {0, 0, 400, 300});
  p.SetXLimits(0, 1);
  p.SetYLimits(0, 1);
  p.Layout();
  const Box r = p.plot_rect();
  // A 1 pt line whose centre lies on a pixel row's centre covers that row.
  const int row = static_cast<int>(std::floor(r.y)) + 40;
  const double y = 1.0 - (row + 0.5 - r.y) / r.height;
  const Rgb red{200, 0, 0};
  p.Line({0.1, 0.9}, {y, y}, red, 1.0);
  EXPECT_NEAR(p.ToPoint(0.5, y).y, row + 0.5, 1e-9);
  RasterSurface& img = fig.raster();
  for (int x = static_cast<int>(p.ToPoint(0.2, y).x); x < p.ToPoint(0.8, y).x; ++x) {
    EXPECT_TRUE(IsColour(img, x, row, red, 2)) << x;
    // Two rows away: the background, or a vertical grid line's blend of grid and background.
    for (int off : {-2, 2}) EXPECT_TRUE(IsColour(img, x, row + off, style.background, 30)) << x;
  }
}

TEST(Mapping, ADiagonalLinePassesThroughItsPredictedPixels) {
  const PlotStyle style = Exact();
  Figure fig(500, 500, style);
  Panel p(fig, {0, 0, 500, 500});
  p.SetXLimits(0, 10);
  p.SetYLimits(-5, 5);
  p.Layout();
  const Rgb green{0, 160, 0};
  p.Line({0, 10}, {-5, 5}, green, 3.0);
  RasterSurface& img = fig.raster();
  for (double x = 1; x <= 9; x += 0.5) {
    const Pt c = p.ToPoint(x, x - 5);
    EXPECT_TRUE(IsColour(img, int(c.x), int(c.y), green, 40)) << x;
    // 6 px off the line, perpendicular, is background.
    EXPECT_TRUE(IsColour(img, int(c.x + 6), int(c.y + 6), style.background, 0) ||
                IsColour(img, int(c.x + 6), int(c.y + 6), style.grid, 0))
        << x;
  }
}

TEST(Mapping, EqualAspectGivesOneScaleOnBothAxes) {
  Figure fig(800, 300, Exact());
  Panel p(fig, {0, 0, 800, 300});
  p.Include({-0.1, 0.1}, {0.0, 0.4});
  p.SetEqualAspect(true);
  p.Layout();
  const double sx = (p.ToPoint(1, 0).x - p.ToPoint(0, 0).x);
  const double sy = (p.ToPoint(0, 0).y - p.ToPoint(0, 1).y);
  EXPECT_NEAR(sx, sy, 1e-9 * sx);
  // The data is still inside.
  EXPECT_LE(p.x_lo(), -0.1);
  EXPECT_GE(p.x_hi(), 0.1);
  EXPECT_LE(p.y_lo(), 0.0);
  EXPECT_GE(p.y_hi(), 0.4);
}

TEST(Mapping, AlignedPanelsShareTheirPlotEdges) {
  Figure fig(300, 400, Exact());
  Panel a(fig, {0, 0, 300, 200});
  a.SetYLabel("small");
  a.SetYLimits(0, 1);
  Panel b(fig, {0, 200, 300, 200});
  b.SetYLabel("a much longer axis title");
  b.SetYLimits(-123456, 123456);  // wide tick labels
  a.SetXLimits(0, 10);
  b.SetXLimits(0, 10);
  AlignPlots({&a, &b});
  a.Layout();
  b.Layout();
  EXPECT_DOUBLE_EQ(a.plot_rect().x, b.plot_rect().x);
  EXPECT_DOUBLE_EQ(a.plot_rect().right(), b.plot_rect().right());
  EXPECT_GT(a.plot_rect().x, 40);  // b's wide labels moved a's plot too
}

// Draws a panel from the given data and checks that it has a frame and at least two ticks a side.
void ExpectAxesDrawn(const std::vector<double>& x, const std::vector<double>& y,
                     bool log_y = false) {
  PlotStyle style = Exact();
  style.thin_line_pt = 2;  // a frame that covers whole pixels
  Figure fig(300, 200, style);
  Panel p(fig, {0, 0, 300, 200});
  p.SetLogY(log_y);
  p.SetXLabel("$x$ (m)");
  p.SetYLabel("$y$ (m)");
  p.Include(x, y);
  p.Layout();
  p.Line(x, y, style.palette[0], 2);
  p.Markers(x, y, style.palette[1], 3);
  p.Finish();
  EXPECT_GE(p.x_ticks().values.size(), 2u);
  EXPECT_GE(p.y_ticks().values.size(), log_y ? 1u : 2u);
  EXPECT_LT(p.x_lo(), p.x_hi());
  EXPECT_LT(p.y_lo(), p.y_hi());
  const Box r = p.plot_rect();
  EXPECT_GT(r.width, 0);
  EXPECT_GT(r.height, 0);
  // The frame's corners are the foreground colour.
  EXPECT_TRUE(IsColour(fig.raster(), int(r.x), int(r.y), style.foreground, 60));
  EXPECT_TRUE(IsColour(fig.raster(), int(r.right()), int(r.bottom()), style.foreground, 60));
}

TEST(Degenerate, EmptyConstantNanAndSinglePointStillDrawAxes) {
  ExpectAxesDrawn({}, {});
  ExpectAxesDrawn({1, 2, 3}, {5, 5, 5});
  ExpectAxesDrawn({0, 0}, {0, 0});
  ExpectAxesDrawn({kNaN, kNaN}, {kNaN, kNaN});
  ExpectAxesDrawn({1, kNaN, 3}, {2, 4, kNaN});
  ExpectAxesDrawn({2.5}, {-1.0});
  ExpectAxesDrawn({1, 2, 3}, {0, -1, kNaN}, /*log_y=*/true);  // nothing positive
  ExpectAxesDrawn({1, 2, 3}, {0.1, 0.01, 1e-4}, /*log_y=*/true);
}

TEST(Text, NeverLeavesThePage) {
  const PlotStyle style = Exact();
  Figure fig(200, 100, style);
  for (auto [h, v] : {std::pair{HAlign::kRight, VAlign::kBottom}, {HAlign::kLeft, VAlign::kTop}}) {
    const Box r =
        fig.DrawText("a fairly long label", {0, 0}, h, v, TextRole::kTitle, style.foreground);
    EXPECT_GE(r.x, 0);
    EXPECT_GE(r.y, 0);
    EXPECT_LE(r.right(), fig.width_pt());
    EXPECT_LE(r.bottom(), fig.height_pt());
  }
  const Box v = fig.DrawText("torque (N\u00B7m)", {199, 50}, HAlign::kLeft, VAlign::kCenter,
                             TextRole::kLabel, style.foreground, /*vertical=*/true);
  EXPECT_LE(v.right(), fig.width_pt());
  EXPECT_GT(v.height, v.width);  // vertical text is taller than wide
}

// The ink of a text lands inside the box DrawText reports, turned or not.
TEST(Text, InkLiesInsideItsBox) {
  PlotStyle style = Exact();
  style.dpi = 4 * kPtPerInch;  // 4 px a point: the glyphs' edges are sharp
  for (bool vertical : {false, true}) {
    Figure fig(200, 200, style);
    const Box b = fig.DrawText("Ag $x_W$ (N\u00B7m)", {100, 100}, HAlign::kCenter, VAlign::kCenter,
                               TextRole::kTitle, {0, 0, 0}, vertical);
    RasterSurface& img = fig.raster();
    int inside = 0, outside = 0;
    for (int y = 0; y < img.height_px(); ++y) {
      for (int x = 0; x < img.width_px(); ++x) {
        if (IsColour(img, x, y, style.background, 8)) continue;
        const double px = (x + 0.5) / 4, py = (y + 0.5) / 4;
        const bool in = px >= b.x && px <= b.right() && py >= b.y && py <= b.bottom();
        (in ? inside : outside) += 1;
      }
    }
    EXPECT_GT(inside, 500) << vertical;
    EXPECT_EQ(outside, 0) << vertical;
  }
}

TEST(Text, TickLabelsOfANarrowPanelDoNotOverlap) {
  const PlotStyle style = Exact();
  Figure fig(150, 300, style);
  Panel p(fig, {0, 0, 150, 300});
  p.Include({-123456.0, 987654.0}, {0.001, 0.0042});
  p.Layout();
  p.Finish();
  const Ticks& xt = p.x_ticks();
  ASSERT_GE(xt.values.size(), 2u);
  for (size_t i = 1; i < xt.values.size(); ++i) {
    const double gap = p.ToPoint(xt.values[i], 0).x - p.ToPoint(xt.values[i - 1], 0).x;
    const double half_widths =
        (fig.TextSize(FormatTick(xt.values[i - 1], xt.decimals), TextRole::kBody).width +
         fig.TextSize(FormatTick(xt.values[i], xt.decimals), TextRole::kBody).width) /
        2.0;
    EXPECT_GT(gap, half_widths) << i;
  }
  const Ticks& yt = p.y_ticks();
  const double row_h = fig.TextSize("0", TextRole::kBody).height;
  for (size_t i = 1; i < yt.values.size(); ++i) {
    EXPECT_GT(p.ToPoint(0, yt.values[i - 1]).y - p.ToPoint(0, yt.values[i]).y, row_h);
  }
  // The widest y tick label fits left of the plot.
  double widest = 0;
  for (double v : yt.values) {
    widest = std::max(widest, fig.TextSize(FormatTick(v, yt.decimals), TextRole::kBody).width);
  }
  EXPECT_LT(widest, p.plot_rect().x);
}

TEST(Text, AShortPanelKeepsTwoTicks) {
  const PlotStyle style = Exact();
  Figure fig(300, 60, style);
  Panel p(fig, {0, 0, 300, 60});
  p.SetYLimits(-6.9, 6.8);
  p.Layout();
  EXPECT_GE(p.y_ticks().values.size(), 2u);
}

TEST(Legend, RowsShareTheEntriesOut) {
  const PlotStyle style = Exact();
  Figure fig(300, 100, style);
  std::vector<LegendEntry> entries;
  for (const char* label : {"one", "two", "three", "four", "five"}) {
    entries.push_back({label, style.foreground});
  }
  EXPECT_EQ(fig.LegendRows(entries, 1e6).size(), 1u);
  // The narrowest width that still takes the first four on one row: greedy rows of 4 + 1 entries,
  // shared out as 3 + 2.
  double width = 1;
  while (fig.LegendRows(entries, width).size() > 2) width += 1;
  const auto rows = fig.LegendRows(entries, width);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].size(), 3u);
  EXPECT_EQ(rows[1].size(), 2u);
}

TEST(Output, APageIsSizedInPointsAndWholePixels) {
  PlotStyle style;
  style.format = {"png"};
  style.dpi = 300;
  Figure fig(85 * kPtPerMm, 40 * kPtPerMm, style);
  EXPECT_EQ(fig.raster().width_px(), 1004);  // 85 mm at 300 px/in
  EXPECT_EQ(fig.raster().height_px(), 472);
  EXPECT_NEAR(fig.width_pt() * style.dpi / kPtPerInch, 1004, 1e-9);
  EXPECT_EQ(FormatsOf(PlotStyle{}),
            (std::vector<Format>{Format::kPng, Format::kSvg, Format::kPdf}));
}

}  // namespace
}  // namespace render::detail
