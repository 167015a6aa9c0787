// `gaitlab view` in a real browser (headless Chromium, as the live page's test): two tiny runs
// trained for the test are overlaid in one chart (both runs' colours in it), a mouse moved onto a
// known point of one run's curve shows that point's value from its train.csv in the tooltip, and
// the finished run's figure is drawn on the page, with its summary and the config keys in which
// the runs differ. Skipped where Chromium is not installed. Set GAITLAB_LIVE_LOOK_DIR to keep the
// screenshots for a look.

#include <cmath>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "tests/app/chromium.h"
#include "tests/app/gaitlab_process.h"
#include "tests/app/real_rig.h"
#include "tests/app/screenshot.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Background;
using gaitlab_test::CountColour;
using gaitlab_test::Drawn;
using gaitlab_test::KeepForLook;
using gaitlab_test::Slurp;
using gaitlab_test::WaitUntil;

constexpr int kWidth = 1400;
constexpr int kHeight = 1000;
const cv::Size kViewport(kWidth, kHeight);

// Where the page's pointer should go for a data point of a chart: its place in the viewport.
nlohmann::json PointOnChart(gaitlab_test::Chromium& browser, const std::string& chart, double x,
                            double y) {
  return browser.Evaluate("(() => { const c = document.getElementById('" + chart +
                          "'), r = c.getBoundingClientRect(); return [r.left + c.chart.px(" +
                          std::to_string(x) + "), r.top + c.chart.py(" + std::to_string(y) +
                          ")]; })()");
}

TEST(ViewBrowser, TwoRunsOverlaidAValueUnderThePointerAndARunsFigures) {
  const std::optional<fs::path> chromium = gaitlab_test::FindChromium();
  if (!chromium) GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";

  // Two runs of the tiny experiment, side by side: alpha with its figures, beta on another seed.
  const fs::path dir = gaitlab_test::TempDir("view_browser");
  gaitlab_test::WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  {
    Background alpha(
        "run tiny.yaml --out runs --set name=alpha --set train.max_attempts=8 "
        "--set output.figures=true "
        "--set render.video=false --set 'render.format=[png]'",
        dir, dir / "alpha.out", dir / "alpha.err");
    Background beta("run tiny.yaml --out runs --set name=beta --set train.max_attempts=8 --seed 2",
                    dir, dir / "beta.out", dir / "beta.err");
    ASSERT_EQ(alpha.Wait(), 0) << Slurp(dir / "alpha.err");
    ASSERT_EQ(beta.Wait(), 0) << Slurp(dir / "beta.err");
  }
  const gaitlab_test::Csv alpha_train = gaitlab_test::ReadCsv(dir / "runs/alpha/train.csv");

  Background view("view runs --port 0", dir, dir / "view.out", dir / "view.err");
  std::string url;
  ASSERT_TRUE(WaitUntil([&] {
    std::smatch m;
    const std::string out = Slurp(dir / "view.out");
    if (std::regex_search(out, m, std::regex(R"(^(http://127\.0\.0\.1:[0-9]+/)\n)"))) url = m[1];
    return !url.empty() || !view.running();
  }));
  ASSERT_FALSE(url.empty()) << Slurp(dir / "view.err");

  gaitlab_test::Chromium browser(*chromium, dir, kWidth, kHeight);
  ASSERT_TRUE(browser.ok()) << Slurp(dir / "chromium.log");
  browser.Navigate(url);
  ASSERT_TRUE(WaitUntil([&] {
    return browser.Evaluate(
               "typeof loaded !== 'undefined' && loaded && state.picked.length === 2 "
               "&& document.getElementById('return').chart != null") == true;
  })) << browser.Evaluate("typeof state === 'undefined' ? null : state.picked").dump();
  // No smoothing: the curve goes through train.csv's values.
  browser.Evaluate(
      "(() => { const s = document.getElementById('smoothing'); s.value = 0; "
      "s.dispatchEvent(new Event('input')); })()");

  // Overlaid: the return chart holds alpha's line in the first colour and beta's in the second.
  const std::vector<unsigned char> overlay_png = browser.Screenshot();
  KeepForLook(overlay_png, "view_overlay.png");
  const cv::Mat overlay = gaitlab_test::DecodePng(overlay_png);
  ASSERT_EQ(overlay.size(), kViewport);
  EXPECT_EQ(browser.Evaluate("state.color[state.picked[0]]"), "#0072B2");
  EXPECT_EQ(browser.Evaluate("runById(state.picked[0]).name"), "runs/alpha");
  const cv::Rect chart = gaitlab_test::Box(browser, "return", kViewport);
  ASSERT_GT(chart.area(), 200 * 100);
  EXPECT_GT(CountColour(overlay(chart), 0, 114, 178), 150);  // alpha, #0072B2
  EXPECT_GT(CountColour(overlay(chart), 213, 94, 0), 150);   // beta, #D55E00

  // The pointer on alpha's 5th attempt: the tooltip says the attempt and its return.
  constexpr std::size_t kRow = 4;
  const double attempt = alpha_train.Number(kRow, "attempt");
  const double ret = alpha_train.Number(kRow, "return");
  const nlohmann::json at = PointOnChart(browser, "return", attempt, ret);
  ASSERT_TRUE(at.is_array()) << at.dump();
  browser.MoveMouse(at[0].get<double>(), at[1].get<double>());
  std::string tip;
  ASSERT_TRUE(WaitUntil(
      [&] {
        const nlohmann::json t = browser.Evaluate(
            "(() => { const t = document.getElementById('chart-tip'); "
            "return t && t.style.display === 'block' ? t.textContent : null; })()");
        if (t.is_string()) tip = t;
        return !tip.empty();
      },
      std::chrono::seconds(10)));
  const std::vector<unsigned char> hover_png = browser.Screenshot();
  KeepForLook(hover_png, "view_hover.png");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(tip, m, std::regex(R"(^attempt: ([0-9.]+)\n)"))) << tip;
  EXPECT_EQ(std::stod(m[1]), attempt) << tip;
  ASSERT_TRUE(std::regex_search(tip, m, std::regex(R"(runs/alpha: (-?[0-9.e+-]+))"))) << tip;
  EXPECT_NEAR(std::stod(m[1]), ret, 1e-4 * std::max(1.0, std::abs(ret))) << tip;
  EXPECT_NE(tip.find("runs/beta: "), std::string::npos) << tip;  // beta's value there too
  // The tooltip is on the screen, beside the pointer.
  const cv::Rect tip_box = gaitlab_test::Box(browser, "chart-tip", kViewport);
  ASSERT_GT(tip_box.area(), 40 * 20);
  EXPECT_GT(Drawn(gaitlab_test::DecodePng(hover_png)(tip_box), 150), 50);

  // alpha's figures: the learning curve drawn on the page, from the run folder's PNG.
  ASSERT_TRUE(WaitUntil([&] {
    return browser.Evaluate(
               "(() => { const f = document.getElementById('figure-learning_curve'); "
               "if (!f || !f.complete || !f.naturalWidth) return false; "
               "f.scrollIntoView(); return true; })()") == true;
  })) << Slurp(dir / "view.err");
  const std::vector<unsigned char> figure_png = browser.Screenshot();
  KeepForLook(figure_png, "view_figure.png");
  const cv::Mat shot = gaitlab_test::DecodePng(figure_png);
  const cv::Rect figure = gaitlab_test::Box(browser, "figure-learning_curve", kViewport);
  ASSERT_GT(figure.area(), 300 * 200);
  EXPECT_GT(Drawn(shot(figure)), figure.area() / 50);
  EXPECT_GT(CountColour(shot(figure), 0, 114, 178), 100);  // its curves, in the figures' blue
  // Beside them: both summaries, and the keys in which alpha and beta differ (name and seed).
  const std::string summary = browser.Evaluate("document.getElementById('summary').textContent");
  EXPECT_NE(summary.find("tracking_rms_mm"), std::string::npos);
  const std::string diff = browser.Evaluate("document.getElementById('config-diff').textContent");
  EXPECT_NE(diff.find("seed"), std::string::npos) << diff;
  EXPECT_NE(diff.find("output.figures"), std::string::npos) << diff;
  EXPECT_EQ(diff.find("dqn.lr"), std::string::npos) << diff;  // the same in both

  view.Signal(SIGINT);
  EXPECT_EQ(view.Wait(), 0) << Slurp(dir / "view.err");
  fs::remove_all(dir);
}

}  // namespace
