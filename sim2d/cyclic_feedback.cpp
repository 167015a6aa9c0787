#include "sim2d/cyclic_feedback.h"

namespace sim2d {
namespace {

// Times are sums of sub-steps: a sample or an arrival this close to a boundary counts as on it.
constexpr double kTimeTolerance_s = 1e-9;

}  // namespace

CyclicFeedback::CyclicFeedback(const MotorConfig& motor)
    : period_s_(motor.odrive_feedback_period_s),
      latency_s_(motor.odrive_feedback_latency_s),
      phase_s_(motor.odrive_feedback_phase_s) {}

void CyclicFeedback::Restart(const JointVector& q_rad, const JointVector& omega_rad_s) {
  in_flight_.clear();
  held_ = {q_rad, omega_rad_s};
  held_sample_t_s_ = 0.0;
  next_sample_t_s_ = phase_s_;
}

void CyclicFeedback::Sample(double t_s, const JointVector& q_rad, const JointVector& omega_rad_s) {
  while (next_sample_t_s_ <= t_s + kTimeTolerance_s) {
    in_flight_.push_back({next_sample_t_s_, {q_rad, omega_rad_s}});
    next_sample_t_s_ += period_s_;
  }
}

const CyclicFeedback::Estimate& CyclicFeedback::Received(double t_s) {
  while (!in_flight_.empty() &&
         in_flight_.front().sample_t_s + latency_s_ <= t_s + kTimeTolerance_s) {
    held_ = in_flight_.front().estimate;
    held_sample_t_s_ = in_flight_.front().sample_t_s;
    in_flight_.pop_front();
  }
  return held_;
}

}  // namespace sim2d
