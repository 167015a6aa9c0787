// Figures across runs: the torque comparison, grouped bars, a table, and the gait figure, from
// synthetic run folders. Set GAITLAB_RENDER_LOOK_DIR to keep the figures for a look.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "render/compare_figures.h"

#include "tests/render/fixture.h"

namespace render {
namespace {

namespace fs = std::filesystem;

using render_test::KeepForLook;

// A fresh folder per test and process, apart from figures_test's (same program, same pid).
std::string TempDir(const std::string& name) {
  return render_test::TempDir("cmp_" + name);
}

// Pixels within tol of colour c in each row band [y0, y1).
int CountColour(const cv::Mat& bgr, Rgb c, int y0, int y1, int tol = 40) {
  int n = 0;
  for (int r = std::max(0, y0); r < std::min(bgr.rows, y1); ++r) {
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, col);
      if (std::abs(p[2] - c.r) <= tol && std::abs(p[1] - c.g) <= tol &&
          std::abs(p[0] - c.b) <= tol) {
        ++n;
      }
    }
  }
  return n;
}

// Rows (top to bottom) where colour c appears, as [first, last].
std::pair<int, int> RowSpan(const cv::Mat& bgr, Rgb c, int x0, int x1, int tol = 40) {
  int first = -1, last = -1;
  for (int r = 0; r < bgr.rows; ++r) {
    for (int col = std::max(0, x0); col < std::min(bgr.cols, x1); ++col) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, col);
      if (std::abs(p[2] - c.r) <= tol && std::abs(p[1] - c.g) <= tol &&
          std::abs(p[0] - c.b) <= tol) {
        if (first < 0) first = r;
        last = r;
        break;
      }
    }
  }
  return {first, last};
}

TEST(Compare, TorqueComparisonStacksRunsOnOneScale) {
  const std::string a = TempDir("a"), b = TempDir("b");
  render_test::FixtureOptions o;
  render_test::WriteFixtureRun(a, o);
  o.torque_scale = 0.4;  // the "with torque reward" run: smaller torques
  render_test::WriteFixtureRun(b, o);
  const std::string out = (fs::path(TempDir("out")) / "torque_comparison.png").string();
  const PlotStyle style;
  DrawTorqueComparison({a, b}, {"without torque reward", "with torque reward"}, out,
                       {kNaN, kNaN, kNaN}, style);
  KeepForLook(out);
  const cv::Mat img = cv::imread(out);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, render_test::PngWidth(style.width_mm, style.dpi));
  // On one torque scale the smaller run's hip curve spans fewer rows than the larger one's: the
  // rows where the hip's blue appears right of the legend form two bands, one per panel.
  std::vector<std::pair<int, int>> bands;
  for (int r = 0; r < img.rows; ++r) {
    if (CountColour(img(cv::Rect(img.cols / 2, 0, img.cols / 2, img.rows)), style.palette[0], r,
                    r + 1) == 0) {
      continue;
    }
    if (bands.empty() || r > bands.back().second + 10) {
      bands.push_back({r, r});
    } else {
      bands.back().second = r;
    }
  }
  ASSERT_EQ(bands.size(), 2u);
  const double ratio =
      double(bands[1].second - bands[1].first) / (bands[0].second - bands[0].first);
  EXPECT_NEAR(ratio, 0.4, 0.05);
  const cv::Mat bottom = img(cv::Rect(0, bands[1].first, img.cols, img.rows - bands[1].first));
  for (int j = 0; j < 3; ++j) EXPECT_GT(CountColour(bottom, style.palette[j], 0, bottom.rows), 100);
}

// Each run's torques are followed by its differences |τi| − |τj| (the pair colours, palette entries
// 3–5, under each run's torque band), and the motors' limits are drawn when asked.
TEST(Compare, TorqueComparisonShowsEachRunsDifferencesAndTheLimit) {
  const std::string a = TempDir("da"), b = TempDir("db");
  render_test::FixtureOptions o;
  render_test::WriteFixtureRun(a, o);
  o.torque_scale = 0.4;
  render_test::WriteFixtureRun(b, o);
  const std::string dir = TempDir("dout");
  const std::string with = (fs::path(dir) / "with_limit.png").string();
  const std::string without = (fs::path(dir) / "without_limit.png").string();
  const PlotStyle style;
  DrawTorqueComparison({a, b}, {"a", "b"}, without, {kNaN, kNaN, kNaN}, style);
  // A limit just beyond the data is drawn on the axis (FitTorqueAxis widens to it).
  const std::vector<EvalStep> eval = ReadEvalCsv((fs::path(a) / "eval.csv").string());
  double peak = 0;
  for (const EvalStep& e : eval) {
    for (double t : e.tau_nm) peak = std::max(peak, std::abs(t));
  }
  const double limit = 1.1 * peak;
  DrawTorqueComparison({a, b}, {"a", "b"}, with, {limit, limit, limit}, style);
  KeepForLook(with);
  const cv::Mat img = cv::imread(without), limited = cv::imread(with);
  ASSERT_FALSE(img.empty());
  ASSERT_FALSE(limited.empty());
  // Rows holding the hip's blue (torque panels) and the first pair's colour (difference panels),
  // right of the legend: they alternate torque, difference, torque, difference.
  auto first_row = [&](const cv::Mat& m, Rgb colour, int from) {
    for (int r = from; r < m.rows; ++r) {
      if (CountColour(m(cv::Rect(m.cols / 2, 0, m.cols / 2, m.rows)), colour, r, r + 1) > 0)
        return r;
    }
    return -1;
  };
  const int legend_end = img.rows / 10;
  const int torque_a = first_row(img, style.palette[0], legend_end);
  const int diff_a = first_row(img, style.palette[3], legend_end);
  ASSERT_GT(torque_a, 0);
  ASSERT_GT(diff_a, torque_a);
  const int torque_b = first_row(img, style.palette[0], diff_a);
  ASSERT_GT(torque_b, diff_a);
  EXPECT_GT(first_row(img, style.palette[3], torque_b), torque_b);
  // The limit lines add foreground pixels the unlimited figure lacks.
  EXPECT_GT(CountColour(limited, style.foreground, 0, limited.rows),
            CountColour(img, style.foreground, 0, img.rows));
}

TEST(Compare, TorqueComparisonNeedsOneLabelPerRun) {
  EXPECT_THROW(DrawTorqueComparison({"x"}, {}, "/tmp/never.png"), std::invalid_argument);
  const std::string msg = [&] {
    try {
      DrawTorqueComparison({"/nonexistent_run"}, {"a"}, "/tmp/never.png");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(msg.find("/nonexistent_run/eval.csv"), std::string::npos) << msg;
}

TEST(Compare, GroupedBarsShowMeansErrorsAndSeeds) {
  GroupedBars bars;
  bars.title = "Torque difference by load";
  bars.x_label = "load (kg)";
  bars.y_label = "torque difference (N\u00B7m)";
  bars.groups = {"3 kg", "4 kg", "7 kg"};
  bars.series = {"without torque reward", "with torque reward"};
  bars.values = {{{4.1, 4.5, 3.9}, {2.9, 3.2, 3.0}},
                 {{5.2, 5.6, 5.0}, {3.6, 3.4, 4.0}},
                 {{8.9, 9.5, 8.1}, {5.9, 6.3, std::nan("")}}};
  const PlotStyle style;
  const std::string out = (fs::path(TempDir("bars")) / "bars.png").string();
  DrawGroupedBars(bars, out, style);
  KeepForLook(out);
  const cv::Mat img = cv::imread(out);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.rows, render_test::PngWidth(style.panel_height_mm, style.dpi));
  const int a = CountColour(img, style.palette[0], 0, img.rows, 20);
  const int b = CountColour(img, style.palette[1], 0, img.rows, 20);
  EXPECT_GT(a, 1000);
  EXPECT_GT(b, 1000);
  // Bars are drawn to their means: the first series' total is larger, so is its ink.
  EXPECT_GT(a, b);

  bars.values.pop_back();
  EXPECT_THROW(DrawGroupedBars(bars, out, style), std::invalid_argument);
}

TEST(Compare, TableGrowsByOneRowHeightPerRow) {
  Table t;
  t.title = "torque_diff_nm by load_kg";
  t.header = {"load (kg)", "torque reward", "torque diff (N\u00B7m)", "seeds"};
  t.rows = {{"3", "off", "4.17", "3"}, {"3", "on", "3.03", "3"}, {"7", "off", "8.83", "3"}};
  const std::string dir = TempDir("table");
  const std::string out3 = (fs::path(dir) / "table.png").string();
  DrawTable(t, out3);
  KeepForLook(out3);
  t.rows.push_back({"7", "on", "6.10", "2"});
  t.rows.push_back({"4", "off", "5.27", "3"});
  const std::string out5 = (fs::path(dir) / "table5.png").string();
  DrawTable(t, out5);
  const cv::Mat i3 = cv::imread(out3), i5 = cv::imread(out5);
  ASSERT_FALSE(i3.empty());
  ASSERT_FALSE(i5.empty());
  EXPECT_EQ(i3.cols, i5.cols);
  // Two more rows of equal height: the height difference is even and the same per row.
  const int per_row = (i5.rows - i3.rows) / 2;
  EXPECT_GT(per_row, 10);
  EXPECT_LE(std::abs((i5.rows - i3.rows) - 2 * per_row), 1);
  t.rows.push_back({"1", "2", "3", "4", "5"});
  EXPECT_THROW(DrawTable(t, out5), std::invalid_argument);
}

// [left, right] ink (dark pixel) columns of each text line of an image, top to bottom.
std::vector<std::pair<int, int>> InkLines(const cv::Mat& bgr) {
  std::vector<std::pair<int, int>> lines;
  bool in_line = false;
  for (int r = 0; r < bgr.rows; ++r) {
    int left = bgr.cols, right = -1, dark = 0;
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, col);
      if (p[0] + p[1] + p[2] < 3 * 170) {
        left = std::min(left, col);
        right = std::max(right, col);
        ++dark;
      }
    }
    // A rule across the table (a solid dark row) is not text.
    const bool ink = right >= 0 && dark < bgr.cols / 2;
    if (ink && !in_line) lines.push_back({left, right});
    if (ink)
      lines.back() = {std::min(lines.back().first, left), std::max(lines.back().second, right)};
    in_line = ink;
  }
  return lines;
}

TEST(Compare, TableRightAlignsANumberColumn) {
  Table numbers;
  numbers.header = {"value"};
  numbers.rows = {{"1"}, {"22.5"}, {"333.25"}, {"n/a"}};
  const std::string dir = TempDir("align");
  DrawTable(numbers, (fs::path(dir) / "n.png").string());
  const auto n = InkLines(cv::imread((fs::path(dir) / "n.png").string()));
  ASSERT_EQ(n.size(), 5u);  // header and four rows
  // Right edges agree within a glyph's side bearing ("1" has a wide one); left edges do not.
  for (const auto& line : n) EXPECT_NEAR(line.second, n[0].second, 6);
  EXPECT_GT(n[1].first, n[3].first + 10);  // "1" starts well right of "333.25"

  Table words = numbers;
  words.rows = {{"a"}, {"bb"}, {"cccccc"}, {"dd"}};
  DrawTable(words, (fs::path(dir) / "w.png").string());
  const auto w = InkLines(cv::imread((fs::path(dir) / "w.png").string()));
  ASSERT_EQ(w.size(), 5u);
  for (const auto& line : w) EXPECT_NEAR(line.first, w[0].first, 6);
  EXPECT_GT(w[3].second, w[1].second + 10);  // "cccccc" ends well right of "a"
}

TEST(Compare, GaitFigureDrawsEachGaitInItsColour) {
  const std::string flat = TempDir("gait_flat"), ramp = TempDir("gait_ramp");
  render_test::FixtureOptions o;
  o.cycles = 1;
  o.train = false;
  render_test::WriteFixtureRun(flat, o);
  o.cycles = 2;
  o.ramp = true;
  render_test::WriteFixtureRun(ramp, o);
  const std::string out = (fs::path(TempDir("gaits")) / "gaits.png").string();
  const PlotStyle style;
  DrawGaits({(fs::path(flat) / "gait.csv").string(), (fs::path(ramp) / "gait.csv").string()},
            {"normal gait", "with the ramp"}, out, style);
  KeepForLook(out);
  const cv::Mat img = cv::imread(out);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(CountColour(img, style.palette[0], 0, img.rows, 30), 200);
  EXPECT_GT(CountColour(img, style.palette[1], 0, img.rows, 30), 200);
  // The ramp gait rises higher: its colour's topmost row is above the flat gait's (below the
  // title and legend, which take the top 15 %).
  const cv::Mat plot = img(cv::Rect(0, img.rows * 15 / 100, img.cols, img.rows * 85 / 100));
  const auto [f0, f1] = RowSpan(plot, style.palette[0], 0, plot.cols, 30);
  const auto [r0, r1] = RowSpan(plot, style.palette[1], 0, plot.cols, 30);
  (void)f1;
  (void)r1;
  EXPECT_LT(r0, f0);
}

}  // namespace
}  // namespace render
