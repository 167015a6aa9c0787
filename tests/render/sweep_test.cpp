// Figures across seeds: the mean and its 95 % interval, the performance profile's shares, and both
// figures drawn from synthetic logs (bands only where there is more than one seed).

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "render/canvas.h"
#include "render/sweep_figures.h"

#include "tests/render/fixture.h"

namespace render {
namespace {

namespace fs = std::filesystem;

TEST(Stats, MeanWithTheStudentTIntervalOfTheMean) {
  const MeanInterval m = MeanWithInterval({1.0, 2.0, 3.0, kNaN});
  EXPECT_EQ(m.n, 3);
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  // s = 1, t(0.975, 2) = 4.303: 2 ± 4.303 / √3.
  EXPECT_NEAR(m.hi - m.mean, 4.303 / std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(m.mean - m.lo, 4.303 / std::sqrt(3.0), 1e-9);
  const MeanInterval one = MeanWithInterval({0.7});
  EXPECT_DOUBLE_EQ(one.mean, 0.7);
  EXPECT_TRUE(std::isnan(one.lo));  // one seed: no interval
  EXPECT_EQ(MeanWithInterval({}).n, 0);
  // Many seeds: close to the normal's 1.96 s/√n.
  std::vector<double> many;
  for (int i = 0; i < 100; ++i) many.push_back(i % 2);
  const MeanInterval big = MeanWithInterval(many);
  const double sd = std::sqrt(0.25 * 100 / 99);
  EXPECT_NEAR(big.hi - big.mean, 1.96 * sd / 10, 1e-9);
}

TEST(Stats, ShareAtLeastIsTheProfile) {
  const std::vector<double> c{0.5, 1.0, 1.0, 0.9, kNaN};
  EXPECT_DOUBLE_EQ(ShareAtLeast(c, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(ShareAtLeast(c, 0.5), 1.0);  // at or above
  EXPECT_DOUBLE_EQ(ShareAtLeast(c, 0.6), 0.75);
  EXPECT_DOUBLE_EQ(ShareAtLeast(c, 1.0), 0.5);
  EXPECT_TRUE(std::isnan(ShareAtLeast({}, 0.5)));
}

// A training log whose completion rises after `onset` attempts, with greedy evaluations every 10.
std::vector<TrainAttempt> Log(int attempts, int onset, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<TrainAttempt> log;
  long long steps = 0;
  for (int a = 1; a <= attempts; ++a) {
    const double p = 1 / (1 + std::exp(-(a - onset) / 10.0));
    TrainAttempt t;
    t.attempt = a;
    t.completed = u(rng) < p;
    steps += t.completed ? 400 : 100;
    t.total_steps = steps;
    if (a % 10 == 0) {
      t.eval_completion = p > 0.5 ? 1.0 : 0.0;
      t.eval_rms_mm = 2.0 - p;
    }
    log.push_back(t);
  }
  return log;
}

double ColourShare(const cv::Mat& bgr, Rgb c, int tol) {
  int n = 0;
  for (int r = 0; r < bgr.rows; ++r) {
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, col);
      n +=
          std::abs(p[2] - c.r) <= tol && std::abs(p[1] - c.g) <= tol && std::abs(p[0] - c.b) <= tol;
    }
  }
  return double(n) / bgr.total();
}

TEST(SweepFigures, LearningCurvesShowEachConditionsMeanAndBand) {
  std::mt19937_64 rng(11);
  std::vector<SweepCondition> sweep(2);
  sweep[0].label = "reward.path=0.3";
  sweep[1].label = "reward.path=0 (one seed)";
  for (int s = 0; s < 5; ++s) sweep[0].seeds.push_back(Log(200, 60 + 10 * s, rng));
  sweep[1].seeds.push_back(Log(150, 100, rng));
  const std::string dir = render_test::TempDir("sweep");
  const PlotStyle style;
  DrawSweepLearningCurves(sweep, 20, dir + "/learning_sweep.png", style);
  for (const char* ext : {".png", ".svg", ".pdf"}) {
    EXPECT_TRUE(fs::exists(dir + "/learning_sweep" + ext)) << ext;
  }
  render_test::KeepForLook(dir + "/learning_sweep.png");
  const cv::Mat img = cv::imread(dir + "/learning_sweep.png");
  ASSERT_FALSE(img.empty());
  EXPECT_GT(ColourShare(img, style.palette[0], 30), 1e-3);
  EXPECT_GT(ColourShare(img, style.palette[1], 30), 1e-3);
  // The five-seed condition's band (its colour at a quarter over white) is there; the one-seed
  // condition has none.
  const Rgb white{255, 255, 255};
  EXPECT_GT(ColourShare(img, detail::Mix(style.palette[0], white, 0.25), 6), 5e-3);
  EXPECT_LT(ColourShare(img, detail::Mix(style.palette[1], white, 0.25), 6), 1e-4);

  EXPECT_THROW(DrawSweepLearningCurves({}, 20, dir + "/x.png"), std::invalid_argument);
  sweep[1].seeds.push_back({});
  EXPECT_THROW(DrawSweepLearningCurves(sweep, 20, dir + "/x.png"), std::invalid_argument);
}

TEST(SweepFigures, PerformanceProfileDrawsEverySeries) {
  const std::string dir = render_test::TempDir("profile");
  const PlotStyle style;
  std::vector<ProfileSeries> series{{"nominal training", {1, 1, 1, 0.95, 1, 1, 0.8, 1, 1, 1}},
                                    {"randomized training", {1, 0.5, 0.9, 1, 0.6, 1, 1, 0.98}}};
  DrawPerformanceProfile(series, dir + "/profile.png", 0.95, style);
  render_test::KeepForLook(dir + "/profile.png");
  const cv::Mat img = cv::imread(dir + "/profile.png");
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, render_test::PngWidth(style.width_mm, style.dpi));
  EXPECT_GT(ColourShare(img, style.palette[0], 30), 5e-4);
  EXPECT_GT(ColourShare(img, style.palette[1], 30), 5e-4);
  series[1].completions.push_back(1.5);
  EXPECT_THROW(DrawPerformanceProfile(series, dir + "/x.png"), std::invalid_argument);
  EXPECT_THROW(DrawPerformanceProfile({}, dir + "/x.png"), std::invalid_argument);
}

}  // namespace
}  // namespace render
