// The cyclic encoder estimates of motor.model: odrive_cascade (sim2d/cyclic_feedback.h): which
// sample the host holds, and how old it is, for a drive whose clock is not the host's.
#include "sim2d/cyclic_feedback.h"

#include <gtest/gtest.h>

namespace sim2d {
namespace {

// The joints' angle is the time itself, so a held estimate names the sub-step it was sampled at.
JointVector At(double t_s) {
  return JointVector::Constant(t_s);
}

TEST(CyclicFeedback, TheHostHoldsTheNewestEstimateThatArrived) {
  MotorConfig motor;  // every 10 ms, 0.5 ms in flight, the first sample 5 ms after the restart
  CyclicFeedback feedback(motor);
  feedback.Restart(At(-1.0), JointVector::Zero());
  constexpr double kH = 0.001;
  for (int step = 1; step <= 5; ++step) {
    for (int k = 1; k <= 10; ++k) {
      const double t = ((step - 1) * 10 + k) * kH;
      feedback.Sample(t, At(t), -At(t));
    }
    const double t = step * 0.01;
    const CyclicFeedback::Estimate& held = feedback.Received(t);
    // Sampled at 5, 15, 25, ... ms, each arrived 0.5 ms later: 5 ms old at every control step.
    EXPECT_NEAR(held.q_rad[0], t - 0.005, 1e-12) << step;
    EXPECT_NEAR(held.omega_rad_s[2], -(t - 0.005), 1e-12) << step;
    EXPECT_NEAR(feedback.age_s(t), 0.005, 1e-12) << step;
  }
  // Before the first estimate arrives the host holds the restart's state.
  feedback.Restart(At(-1.0), JointVector::Zero());
  feedback.Sample(0.005, At(0.005), At(0));
  EXPECT_EQ(feedback.Received(0.0054).q_rad[1], -1.0);
  EXPECT_EQ(feedback.Received(0.0055).q_rad[1], 0.005);
}

// A sample time between sub-step ends takes the state at the next end; a slower feedback than the
// host's loop leaves some steps with no new estimate.
TEST(CyclicFeedback, ASlowFeedbackAgesBetweenItsFrames) {
  MotorConfig motor;
  motor.odrive_feedback_period_s = 0.025;
  motor.odrive_feedback_phase_s = 0.0125;
  motor.odrive_feedback_latency_s = 0.001;
  CyclicFeedback feedback(motor);
  feedback.Restart(At(0), JointVector::Zero());
  constexpr double kH = 0.002;
  double received_at_40ms = 0, received_at_50ms = 0;
  for (int k = 1; k <= 25; ++k) {
    const double t = k * kH;
    feedback.Sample(t, At(t), JointVector::Zero());
    if (k == 20) received_at_40ms = feedback.Received(t).q_rad[0];
    if (k == 25) received_at_50ms = feedback.Received(t).q_rad[0];
  }
  // Sampled at 12.5 ms (taken at the 14 ms end) and 37.5 ms (at 38 ms), arrived at 13.5 and 38.5.
  EXPECT_NEAR(received_at_40ms, 0.038, 1e-12);
  EXPECT_NEAR(received_at_50ms, 0.038, 1e-12);
  EXPECT_NEAR(feedback.age_s(0.05), 0.05 - 0.0375, 1e-12);
}

}  // namespace
}  // namespace sim2d
