// The live page in a real browser: headless Chromium (Debian's `chromium`) opens the page of a
// short training run, and two screenshots a few seconds apart show the learning curve and the
// limb's frame drawn (not blank) and moving on (they differ); the page's own STOP button then ends
// the run. Skipped where Chromium is not installed. Set GAITLAB_LIVE_LOOK_DIR to keep the
// screenshots for a look.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/app/chromium.h"
#include "tests/app/gaitlab_process.h"
#include "tests/app/live_client.h"
#include "tests/app/real_rig.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Background;
using gaitlab_test::Slurp;
using gaitlab_test::WaitUntil;

constexpr int kWidth = 1280;
constexpr int kHeight = 900;

cv::Mat Decode(const std::vector<unsigned char>& png) {
  if (png.empty()) return {};
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<unsigned char*>(png.data())),
      cv::IMREAD_COLOR);
}

/// An element's box in the screenshot, from the page's own layout.
cv::Rect Box(gaitlab_test::Chromium& browser, const std::string& id) {
  const nlohmann::json r =
      browser.Evaluate("(() => { const b = document.getElementById('" + id +
                       "').getBoundingClientRect(); return [b.x, b.y, b.width, b.height]; })()");
  if (!r.is_array()) return {};
  return cv::Rect(static_cast<int>(r[0]), static_cast<int>(r[1]), static_cast<int>(r[2]),
                  static_cast<int>(r[3])) &
         cv::Rect(0, 0, kWidth, kHeight);
}

/// Pixels of `region` within 40 per channel of an sRGB colour.
int CountColour(const cv::Mat& region, int r, int g, int b) {
  int n = 0;
  for (int y = 0; y < region.rows; ++y) {
    for (int x = 0; x < region.cols; ++x) {
      const cv::Vec3b p = region.at<cv::Vec3b>(y, x);
      if (std::abs(p[2] - r) <= 40 && std::abs(p[1] - g) <= 40 && std::abs(p[0] - b) <= 40) ++n;
    }
  }
  return n;
}

/// Pixels that are not the white of a background.
int Drawn(const cv::Mat& region) {
  cv::Mat gray;
  cv::cvtColor(region, gray, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(gray < 235);
}

int Changed(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff, gray;
  cv::absdiff(a, b, diff);
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(gray > 40);
}

void KeepForLook(const std::vector<unsigned char>& png, const std::string& name) {
  const char* dir = std::getenv("GAITLAB_LIVE_LOOK_DIR");
  if (dir == nullptr) return;
  fs::create_directories(dir);
  std::ofstream(fs::path(dir) / name, std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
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

  const cv::Mat first = Decode(first_png), second = Decode(second_png);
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

}  // namespace
