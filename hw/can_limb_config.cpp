#include "hw/can_limb_config.h"

#include <algorithm>
#include <numbers>

namespace hw {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Config

void CanLimbConfig::Validate() const {
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    base::Require(soft_lower_deg[i] < soft_upper_deg[i], soft_lower_deg[i], "below {}",
                  soft_upper_deg[i]);
  }
  base::Require(homing_speed_rad_s <= velocity_limit_rad_s, homing_speed_rad_s, "at most {}",
                velocity_limit_rad_s);
  base::Require(temperature_warn_c <= temperature_limit_c, temperature_warn_c, "at most {}",
                temperature_limit_c);
}

void CheckRealFitsMotor(const CanLimbConfig& real, const sim2d::MotorConfig& motor) {
  const sim2d::MotorRanges& r = motor.ranges;
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    const sim2d::JointMount mount = motor.mount(i);
    for (const double* deg : {&real.soft_lower_deg[i], &real.soft_upper_deg[i]}) {
      const double p = sim2d::MotorPositionFromJoint(mount, *deg * kRadPerDeg);
      base::Require(p >= r.p_min_rad && p <= r.p_max_rad, *deg,
                    "a joint angle whose motor position (" + base::FormatFixed(p, 3) +
                        " rad with {} and {}) is inside the motor's position range [{}, {}]",
                    motor.gear_ratio[i], motor.zero_offset_rad[i], r.p_min_rad, r.p_max_rad);
    }
    const double v_max = std::min(-r.v_min_rad_s, r.v_max_rad_s) / motor.gear_ratio[i];
    base::Require(real.velocity_limit_rad_s <= v_max, real.velocity_limit_rad_s,
                  "within the motors' speed range ({} and {} over {})", r.v_min_rad_s,
                  r.v_max_rad_s, motor.gear_ratio[i]);
  }
}

}  // namespace hw
