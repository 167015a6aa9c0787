#pragma once
/// The cyclic encoder estimates of `motor.model: odrive_cascade` (docs/design.md §3): an ODrive
/// answers no command; it sends each axis's Encoder_Estimates every motor.odrive_feedback_period_s,
/// and the host's reading is the newest estimate that has reached it. A plant samples its joints'
/// truth into this at each sub-step's end and measures the held estimate at each control step, so
/// the state the policy and the host's law see carries the feedback's age.

#include <deque>

#include "sim2d/limb.h"
#include "sim2d/motor.h"

namespace sim2d {

class CyclicFeedback {
 public:
  /// Angles and speeds the host holds, joint side.
  struct Estimate {
    JointVector q_rad = JointVector::Zero();
    JointVector omega_rad_s = JointVector::Zero();
  };

  /// The rates of `motor` (odrive_feedback_period_s, _latency_s, _phase_s).
  explicit CyclicFeedback(const MotorConfig& motor);
  /// Time restarts at 0 with the host holding the joints' state at rest; the next estimate is
  /// sampled at the phase, then every period.
  void Restart(const JointVector& q_rad, const JointVector& omega_rad_s);
  /// After a sub-step that ended at `t_s` with the joints at q, ω: the estimates whose sample time
  /// fell within that sub-step (later than the previous call's t_s) are taken from this state (the
  /// drive samples at its 8 kHz tick; the plant knows its state at sub-step ends).
  void Sample(double t_s, const JointVector& q_rad, const JointVector& omega_rad_s);
  /// The newest estimate that has reached the host by `t_s` (arrival = sample time + latency).
  const Estimate& Received(double t_s);
  /// How old the held estimate's sample is at `t_s`, s (after Received(t_s)).
  double age_s(double t_s) const { return t_s - held_sample_t_s_; }

 private:
  struct InFlight {
    double sample_t_s;
    Estimate estimate;
  };
  double period_s_;
  double latency_s_;
  double phase_s_;
  double next_sample_t_s_ = 0.0;
  double held_sample_t_s_ = 0.0;
  std::deque<InFlight> in_flight_;
  Estimate held_;
};

}  // namespace sim2d
