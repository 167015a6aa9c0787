#pragma once
/// How the three motors hang on the bus and on their joints (docs/design.md §8): the CAN ids, the
/// mounting of each motor on its joint, and the motors' protocol ranges. Keys of the experiment
/// file's `real` section; the emulator uses the same mounting.
///
/// Joint ↔ motor: θ_joint = direction·p_motor/gear_ratio + zero_offset, so ω_joint =
/// direction·v/gear_ratio and τ_joint = direction·gear_ratio·τ_motor; MIT gains scale by
/// 1/gear_ratio² from joint to motor.

#include <array>

#include "base/fields.h"
#include "hw/mit_protocol.h"
#include "sim2d/motor.h"
#include "sim2d/limb.h"

namespace hw {

/// One motor's mounting on its joint.
struct JointMount {
  /// +1 when the motor's positive direction is the joint's (counter-clockwise), −1 when opposite.
  int direction{1};
  /// Motor output angle per joint angle (an external reduction after the motor's own gearbox).
  double gear_ratio{1.0};
  /// Joint angle at which the motor reads zero, rad.
  double zero_offset_rad{0.0};
};

struct MountConfig {
  std::array<int, sim2d::kNumJoints> can_id{1, 2, 3};
  std::array<int, sim2d::kNumJoints> direction{1, 1, 1};
  std::array<double, sim2d::kNumJoints> gear_ratio{1.0, 1.0, 1.0};
  std::array<double, sim2d::kNumJoints> zero_offset_rad{0.0, 0.0, 0.0};
  /// The MIT firmware's CAN_MASTER.
  int master_can_id{0};
  /// Every joint's motor is this model.
  MotorModel motor;

  template <class V>
  void Describe(V& v) {
    using base::Range;
    // A reply carries its motor's id in one byte.
    v.Field("can_id", can_id, "", Range::Closed(1, 255), "CAN id of each joint's motor, J1 J2 J3");
    v.Field("direction", direction, "", Range::Closed(-1, 1),
            "+1: the motor turns its joint counter-clockwise; −1: clockwise");
    v.Field("gear_ratio", gear_ratio, "1", Range::Closed(0.01, 1000),
            "motor angle per joint angle");
    v.Field("zero_offset_rad", zero_offset_rad, "rad", Range::Closed(-6.2832, 6.2832),
            "joint angle at which each motor reads zero");
    v.Field("master_can_id", master_can_id, "", Range::Closed(0, 0x7FF),
            "CAN id the motors reply to");
    v.Section("motor", motor);
  }
  /// Directions ±1; CAN ids distinct and not the master id. @throws base::RuleBroken.
  void Validate() const;

  JointMount joint(int j) const { return {direction[j], gear_ratio[j], zero_offset_rad[j]}; }
};

/// Joint angle (rad) for a motor position (rad): direction·p/gear_ratio + zero_offset.
double JointAngleFromMotor(const JointMount& joint, double p_motor_rad);
/// Motor position (rad) for a joint angle (rad): the inverse of JointAngleFromMotor.
double MotorPositionFromJoint(const JointMount& joint, double q_rad);
/// A joint-side MIT-law command in the motor's terms: speeds scale by direction·gear_ratio, gains
/// by 1/gear_ratio², torques by direction/gear_ratio.
MitCommand MotorCommandFromJoint(const JointMount& joint, const sim2d::ImpedanceCommand& c);
/// A motor-side command in the joint's terms (the inverse map).
sim2d::ImpedanceCommand JointCommandFromMotor(const JointMount& joint, const MitCommand& c);

}  // namespace hw
