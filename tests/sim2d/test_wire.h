#pragma once
/// Test helper: a second wire model, not MIT, that proves the sim2d::WireModel seam (STYLE item 12)
/// and stands in for the motors' protocol in sim2d's tests (sim2d knows no protocol). Every value
/// is truncated, joint side, to a decimal grid of about MIT's resolution for an AK80-9:
/// angles to 0.5 mrad, speeds to 0.02 rad/s, kp to 0.1 N·m/rad, kd to 0.001 N·m·s/rad, torques to
/// 0.01 N·m.

#include <cmath>
#include <memory>

#include "sim2d/motor.h"
#include "sim2d/wire_model.h"

namespace sim2d::testing {

class TestWire final : public WireModel {
 public:
  static constexpr double kAngleStep_rad = 5e-4;
  static constexpr double kSpeedStep_rad_s = 0.02;
  static constexpr double kKpStep_nm_per_rad = 0.1;
  static constexpr double kKdStep_nm_s_per_rad = 0.001;
  static constexpr double kTorqueStep_nm = 0.01;

  /// x truncated down to a multiple of `step`.
  static double Truncated(double x, double step) { return std::floor(x / step) * step; }

  ImpedanceCommand CommandOverTheWire(const MotorConfig&, int,
                                      const ImpedanceCommand& c) const override {
    return {Truncated(c.p_ref_rad, kAngleStep_rad), Truncated(c.omega_ref_rad_s, kSpeedStep_rad_s),
            Truncated(c.kp_nm_per_rad, kKpStep_nm_per_rad),
            Truncated(c.kd_nm_s_per_rad, kKdStep_nm_s_per_rad),
            Truncated(c.tau_ff_nm, kTorqueStep_nm)};
  }
  JointReading ReadingOverTheWire(const MotorConfig&, int,
                                  const JointReading& truth) const override {
    return {Truncated(truth.q_rad, kAngleStep_rad), Truncated(truth.omega_rad_s, kSpeedStep_rad_s),
            Truncated(truth.tau_nm, kTorqueStep_nm)};
  }
};

inline std::shared_ptr<const WireModel> MakeTestWire() {
  return std::make_shared<TestWire>();
}

}  // namespace sim2d::testing
