// The learning-rate schedules' values at known steps.

#include "agent/lr_schedule.h"

#include <gtest/gtest.h>

namespace agent {
namespace {

TEST(LearningRateScheduleTest, ConstantIgnoresTheEnd) {
  const LearningRateSchedule s(LrDecay::kConstant, 1e-3, 1e-5, 100);
  EXPECT_EQ(s.Value(0), 1e-3);
  EXPECT_EQ(s.Value(50), 1e-3);
  EXPECT_EQ(s.Value(1000), 1e-3);
}

TEST(LearningRateScheduleTest, LinearByHand) {
  const LearningRateSchedule s(LrDecay::kLinear, 1e-3, 1e-4, 100);
  EXPECT_DOUBLE_EQ(s.Value(0), 1e-3);
  EXPECT_DOUBLE_EQ(s.Value(25), 1e-3 - 0.25 * 9e-4);
  EXPECT_DOUBLE_EQ(s.Value(50), 5.5e-4);
  EXPECT_DOUBLE_EQ(s.Value(100), 1e-4);
  EXPECT_DOUBLE_EQ(s.Value(5000), 1e-4);
}

TEST(LearningRateScheduleTest, CosineByHand) {
  const LearningRateSchedule s(LrDecay::kCosine, 1e-3, 1e-4, 100);
  EXPECT_DOUBLE_EQ(s.Value(0), 1e-3);
  // Half-way the cosine is 0: the mean of the ends; a quarter in, (1 + cos(π/4))/2 of the way up.
  EXPECT_NEAR(s.Value(50), 5.5e-4, 1e-15);
  EXPECT_NEAR(s.Value(25), 1e-4 + 9e-4 * (1 + 0.70710678118654752) / 2, 1e-15);
  EXPECT_DOUBLE_EQ(s.Value(100), 1e-4);
  EXPECT_DOUBLE_EQ(s.Value(101), 1e-4);
  // Monotone on the way down.
  for (int t = 1; t <= 100; ++t) EXPECT_LE(s.Value(t), s.Value(t - 1)) << t;
}

}  // namespace
}  // namespace agent
