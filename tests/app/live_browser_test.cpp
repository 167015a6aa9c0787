// The live page in a real browser: headless Chromium (Debian's `chromium`) opens the page of a
// short training run, and two screenshots a few seconds apart show the learning curve and the
// limb's frame drawn (not blank) and moving on (they differ); the page's own STOP button then ends
// the run. A page opened in the middle of a run draws the history so far as it loads, before any
// event arrives, every chart with its axis titles. Skipped where Chromium is not installed. Set
// GAITLAB_LIVE_LOOK_DIR to keep the screenshots for a look.

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "tests/app/chromium.h"
#include "tests/app/gaitlab_process.h"
#include "tests/app/live_client.h"
#include "tests/app/real_rig.h"
#include "tests/app/screenshot.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Background;
using gaitlab_test::Changed;
using gaitlab_test::CountColour;
using gaitlab_test::Drawn;
using gaitlab_test::KeepForLook;
using gaitlab_test::Slurp;
using gaitlab_test::WaitUntil;

constexpr int kWidth = 1280;
constexpr int kHeight = 900;

cv::Rect Box(gaitlab_test::Chromium& browser, const std::string& id) {
  return gaitlab_test::Box(browser, id, cv::Size(kWidth, kHeight));
}

TEST(LiveBrowser, ChromiumShowsTheCurveAndTheFrameDrawnAndMovingAndItsStopEndsTheRun) {
  const std::optional<fs::path> chromium = gaitlab_test::FindChromium();
  if (!chromium) GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";

  const fs::path dir = gaitlab_test::TempDir("live_browser");
  gaitlab_test::WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  Background run(
      "run tiny.yaml --out runs --live 0 --set train.max_attempts=100000 "
      "--set train.max_wall_s=120 --set train.eval_every_attempts=10",
      dir, dir / "out", dir / "err");
  const int port = gaitlab_test::WaitForLivePort(dir / "err", run);
  ASSERT_GT(port, 0) << Slurp(dir / "err");
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";

  gaitlab_test::Chromium browser(*chromium, dir, kWidth, kHeight);
  ASSERT_TRUE(browser.ok()) << Slurp(dir / "chromium.log");
  browser.Navigate(url);
  // What the page has drawn: attempts it holds, and frames it has shown.
  auto page_state = [&] {
    return browser.Evaluate(
        "(() => typeof data === 'undefined' ? null : [data.attempts.length, "
        "document.getElementById('frame').naturalWidth, frameNumber, "
        "document.querySelectorAll('#facts tr').length])()");
  };
  auto drawn = [&](int min_attempts, int min_frames) {
    const nlohmann::json s = page_state();
    return s.is_array() && s[0].get<int>() >= min_attempts && s[1].get<int>() > 0 &&
           s[2].get<int>() >= min_frames && s[3].get<int>() > 0;
  };
  ASSERT_TRUE(WaitUntil([&] { return drawn(12, 2); })) << page_state().dump();
  const std::vector<unsigned char> first_png = browser.Screenshot();
  const nlohmann::json first_state = page_state();
  const int first_attempts = first_state[0];
  const int first_frames = first_state[2];
  // Later: more attempts on the curve, newer frames.
  ASSERT_TRUE(WaitUntil([&] { return drawn(first_attempts + 15, first_frames + 3); }))
      << page_state().dump();
  const std::vector<unsigned char> second_png = browser.Screenshot();
  KeepForLook(first_png, "live_1.png");
  KeepForLook(second_png, "live_2.png");

  const cv::Mat first = gaitlab_test::DecodePng(first_png),
                second = gaitlab_test::DecodePng(second_png);
  ASSERT_FALSE(first.empty());
  ASSERT_EQ(first.size(), cv::Size(kWidth, kHeight));
  ASSERT_EQ(second.size(), first.size());
  const cv::Rect frame = Box(browser, "frame"), chart = Box(browser, "completion");
  ASSERT_GT(frame.area(), 100 * 100);
  ASSERT_GT(chart.area(), 100 * 100);

  for (const cv::Mat* shot : {&first, &second}) {
    // The frame: the limb drawn in the figures' dark foreground, the gait, axes and text.
    EXPECT_GT(Drawn((*shot)(frame)), frame.area() / 50);
    EXPECT_GT(CountColour((*shot)(frame), 34, 34, 34), 300);
    // The chart: its training curve in the first palette colour (#0072B2) over a white plot.
    EXPECT_GT(Drawn((*shot)(chart)), chart.area() / 100);
    EXPECT_GT(CountColour((*shot)(chart), 0, 114, 178), 100);
  }
  // Both moved on: the limb is elsewhere, the curve is longer.
  EXPECT_GT(Changed(first(frame), second(frame)), 200);
  EXPECT_GT(Changed(first(chart), second(chart)), 20);

  // The page's STOP button (with the token the page holds) ends the run as SIGINT would.
  browser.Evaluate("document.getElementById('stop').click()");
  EXPECT_EQ(run.Wait(), 1) << Slurp(dir / "err");
  EXPECT_NE(Slurp(dir / "err").find("live page: STOP pressed"), std::string::npos);
  fs::remove_all(dir);
}

TEST(LiveBrowser, APageOpenedDuringARunDrawsTheHistoryItCameWithAndAxisTitles) {
  const std::optional<fs::path> chromium = gaitlab_test::FindChromium();
  if (!chromium) GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";

  const fs::path dir = gaitlab_test::TempDir("live_history");
  gaitlab_test::WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  Background run(
      "run tiny.yaml --out runs --live 0 --set train.max_attempts=100000 "
      "--set train.max_wall_s=120 --set train.eval_every_attempts=5",
      dir, dir / "out", dir / "err");
  const int port = gaitlab_test::WaitForLivePort(dir / "err", run);
  ASSERT_GT(port, 0) << Slurp(dir / "err");
  // A run with a history: attempts and greedy evaluations before any page was open.
  constexpr int kAttemptsBefore = 15;
  auto client = gaitlab_test::LiveClient(port);
  ASSERT_TRUE(WaitUntil([&] {
    const nlohmann::json s = gaitlab_test::GetJson(*client, "/api/status");
    return s.is_object() && s["attempts"].get<int>() >= kAttemptsBefore && s["evals"] >= 2;
  }));

  gaitlab_test::Chromium browser(*chromium, dir, kWidth, kHeight);
  ASSERT_TRUE(browser.ok()) << Slurp(dir / "chromium.log");
  // A browser that is already running, as a person's is: its network service started (a fresh
  // headless Chromium starts it on its first navigation, seconds on a loaded machine).
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  browser.Navigate(url + "api/status");
  ASSERT_TRUE(WaitUntil([&] {
    return browser.Evaluate("document.body && document.body.textContent.includes('attempts')") ==
           true;
  }));
  browser.Navigate(url);
  // The page draws what it came with while it loads, before its event stream brings anything:
  // no wait for a stream, a timer or another request. (How soon that is depends on the machine,
  // measured, not asserted: rules say no timed tests; see the property first_draw_ms.)
  auto first_draw = [&] {
    return browser.Evaluate("typeof firstDraw === 'undefined' ? null : firstDraw");
  };
  ASSERT_TRUE(WaitUntil([&] { return first_draw().is_object(); }, std::chrono::seconds(20)));
  const std::vector<unsigned char> png = browser.Screenshot();
  KeepForLook(png, "live_history.png");
  const nlohmann::json first = first_draw();
  EXPECT_EQ(first["events"], 0) << first.dump();
  EXPECT_EQ(first["duringLoad"], true) << first.dump();
  EXPECT_GE(browser.Evaluate("history.attempts.length").get<int>(), kAttemptsBefore);
  EXPECT_GE(browser.Evaluate("history.evals.length").get<int>(), 2);
  ::testing::Test::RecordProperty("first_draw_ms", std::to_string(first["ms"].get<double>()));
  std::printf("first draw %.0f ms after the page was opened\n", first["ms"].get<double>());

  const cv::Mat shot = gaitlab_test::DecodePng(png);
  ASSERT_EQ(shot.size(), cv::Size(kWidth, kHeight));
  const cv::Rect completion = Box(browser, "completion");
  ASSERT_GT(completion.area(), 100 * 100);
  EXPECT_GT(CountColour(shot(completion), 0, 114, 178), 100);  // the training curve
  EXPECT_GT(CountColour(shot(completion), 213, 94, 0), 30);    // the greedy evaluations' dots
  // Every chart names both axes, and the names are drawn: dark text in the strip left of the
  // tick labels (the turned y title) and in the strip below them (the x title).
  const nlohmann::json charts = browser.Evaluate(
      "[...document.querySelectorAll('#charts canvas')].map((c) => [c.id, c.chartOpt.xlabel, "
      "c.chartOpt.ylabel])");
  ASSERT_EQ(charts.size(), 6u) << charts.dump();
  for (const nlohmann::json& chart : charts) {
    const std::string id = chart[0];
    EXPECT_TRUE(chart[1].is_string() && !chart[1].get<std::string>().empty()) << id;
    EXPECT_TRUE(chart[2].is_string() && !chart[2].get<std::string>().empty()) << id;
    const cv::Rect box = Box(browser, id);
    ASSERT_GT(box.area(), 100 * 100) << id;
    constexpr int kStripPx = 14;
    const cv::Rect y_title(box.x + 1, box.y + box.height / 4, kStripPx, box.height / 2);
    const cv::Rect x_title(box.x + box.width / 4, box.y + box.height - kStripPx - 1, box.width / 2,
                           kStripPx);
    EXPECT_GT(Drawn(shot(y_title), 150), 20) << id << ": no y axis title drawn";
    EXPECT_GT(Drawn(shot(x_title), 150), 20) << id << ": no x axis title drawn";
  }

  run.Signal(SIGINT);
  EXPECT_EQ(run.Wait(), 1) << Slurp(dir / "err");
  fs::remove_all(dir);
}

}  // namespace
