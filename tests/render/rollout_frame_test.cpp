// One frame of the rollout video as JPEG (what `gaitlab … --live` serves): it decodes at the size
// asked for, draws the limb in the foreground colour and the torque bars in the motors' colours,
// and moves with the step it draws; bad arguments are refused.

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "render/video.h"

#include "tests/render/fixture.h"

namespace render {
namespace {

struct Rollout {
  std::vector<EvalStep> eval;
  std::vector<GaitPoint> gait;
};

Rollout FixtureRollout() {
  const std::string dir = render_test::TempDir("frame");
  render_test::WriteFixtureRun(dir);
  return {ReadEvalCsv(dir + "/eval.csv"), ReadGaitCsv(dir + "/gait.csv")};
}

cv::Mat Decode(const std::vector<std::uint8_t>& jpeg) {
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(jpeg.size()), CV_8UC1, const_cast<std::uint8_t*>(jpeg.data())),
      cv::IMREAD_COLOR);
}

// Pixels within `tol` per channel of colour c (JPEG blurs edges).
int CountColour(const cv::Mat& bgr, Rgb c, int tol) {
  int n = 0;
  for (int r = 0; r < bgr.rows; ++r) {
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, col);
      if (std::abs(p[2] - c.r) <= tol && std::abs(p[1] - c.g) <= tol && std::abs(p[0] - c.b) <= tol)
        ++n;
    }
  }
  return n;
}

TEST(RolloutFrame, DecodesAtItsSizeWithTheLimbAndTheTorqueBars) {
  const Rollout r = FixtureRollout();
  const PlotStyle style;
  const RolloutView view = ComputeRolloutView(r.eval, r.gait, style);
  EXPECT_LT(view.x_lo_mm, view.x_hi_mm);
  EXPECT_LT(view.y_lo_mm, 0.0);  // the ground line is in view
  EXPECT_GT(view.tau_max_nm, 0.0);
  const std::size_t index = 30;
  const std::vector<std::uint8_t> jpeg =
      EncodeRolloutFrameJpeg(r.eval, r.gait, index, 0, view, 640, 360, 80, style);
  ASSERT_GE(jpeg.size(), 4u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);  // JPEG's start-of-image marker
  const cv::Mat image = Decode(jpeg);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 360);
  // The limb's links in the foreground colour, and each motor's bar in its palette colour.
  EXPECT_GT(CountColour(image, style.foreground, 30), 500);
  for (int j = 0; j < 3; ++j) {
    if (std::abs(r.eval[index].tau_nm[j]) > 0.1 * view.tau_max_nm) {
      EXPECT_GT(CountColour(image, style.palette[j], 30), 100) << "J" << j + 1;
    }
  }
}

TEST(RolloutFrame, MovesWithTheStepItDraws) {
  const Rollout r = FixtureRollout();
  const RolloutView view = ComputeRolloutView(r.eval, r.gait);
  const cv::Mat a = Decode(EncodeRolloutFrameJpeg(r.eval, r.gait, 10, 0, view, 480, 270, 90));
  const cv::Mat b = Decode(EncodeRolloutFrameJpeg(r.eval, r.gait, 80, 0, view, 480, 270, 90));
  const cv::Mat again = Decode(EncodeRolloutFrameJpeg(r.eval, r.gait, 10, 0, view, 480, 270, 90));
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1) > 60), 200);
  cv::absdiff(a, again, diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "the same step draws the same frame";
}

TEST(RolloutFrame, UnionGrowsTheView) {
  const RolloutView a{-10, 10, -5, 5, 2};
  const RolloutView b{-20, 5, -1, 8, 1};
  const RolloutView u = RolloutView::Union(a, b);
  EXPECT_EQ(u.x_lo_mm, -20);
  EXPECT_EQ(u.x_hi_mm, 10);
  EXPECT_EQ(u.y_lo_mm, -5);
  EXPECT_EQ(u.y_hi_mm, 8);
  EXPECT_EQ(u.tau_max_nm, 2);
}

TEST(RolloutFrame, BadArgumentsAreRefused) {
  const Rollout r = FixtureRollout();
  const RolloutView view = ComputeRolloutView(r.eval, r.gait);
  const std::size_t n = r.eval.size();
  EXPECT_THROW(EncodeRolloutFrameJpeg(r.eval, r.gait, n, 0, view, 640, 360, 80),
               std::invalid_argument);
  EXPECT_THROW(EncodeRolloutFrameJpeg(r.eval, r.gait, 5, 6, view, 640, 360, 80),
               std::invalid_argument);
  EXPECT_THROW(EncodeRolloutFrameJpeg(r.eval, r.gait, 5, 0, view, 8, 360, 80),
               std::invalid_argument);
  EXPECT_THROW(EncodeRolloutFrameJpeg(r.eval, r.gait, 5, 0, view, 640, 360, 0),
               std::invalid_argument);
  EXPECT_THROW(EncodeRolloutFrameJpeg({}, r.gait, 0, 0, view, 640, 360, 80), std::invalid_argument);
}

}  // namespace
}  // namespace render
