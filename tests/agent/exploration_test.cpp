// ε schedules at known steps.

#include "agent/exploration.h"

#include <cmath>

#include <gtest/gtest.h>

namespace agent {
namespace {

TEST(EpsilonScheduleTest, LinearValuesAtKnownSteps) {
  const EpsilonSchedule s(EpsilonDecay::kLinear, 1.0, 0.05, 100000);
  EXPECT_DOUBLE_EQ(s.Value(0), 1.0);
  EXPECT_NEAR(s.Value(25000), 1.0 - 0.95 * 0.25, 1e-12);
  EXPECT_NEAR(s.Value(50000), 0.525, 1e-12);
  EXPECT_DOUBLE_EQ(s.Value(100000), 0.05);
  EXPECT_DOUBLE_EQ(s.Value(1000000), 0.05);
}

TEST(EpsilonScheduleTest, ExponentialValuesAtKnownSteps) {
  const EpsilonSchedule s(EpsilonDecay::kExponential, 1.0, 0.01, 1000);
  EXPECT_DOUBLE_EQ(s.Value(0), 1.0);
  EXPECT_NEAR(s.Value(500), 0.1, 1e-12);  // the geometric mean of 1 and 0.01
  EXPECT_NEAR(s.Value(250), std::pow(0.01, 0.25), 1e-12);
  EXPECT_DOUBLE_EQ(s.Value(1000), 0.01);
  EXPECT_DOUBLE_EQ(s.Value(5000), 0.01);
  // Each step multiplies ε by the same factor.
  EXPECT_NEAR(s.Value(101) / s.Value(100), s.Value(701) / s.Value(700), 1e-12);
}

TEST(EpsilonScheduleTest, ZeroDecayStepsIsTheEndValue) {
  const EpsilonSchedule s(EpsilonDecay::kLinear, 1.0, 0.2, 0);
  EXPECT_DOUBLE_EQ(s.Value(0), 0.2);
  const EpsilonSchedule up(EpsilonDecay::kLinear, 0.0, 1.0, 10);  // increasing works too
  EXPECT_NEAR(up.Value(3), 0.3, 1e-12);
}

}  // namespace
}  // namespace agent
