#pragma once
/// How the three motors hang on the CAN bus (docs/design.md §8): their ids and the id they answer
/// to. Keys of the experiment file's `real` section; the emulator answers on the same ids. How
/// each motor turns its joint (direction, gear ratio, zero offset) and its protocol ranges are the
/// motor section's (sim2d::MotorConfig), shared with the simulation.

#include <array>
#include <string>

#include "base/fields.h"
#include "sim2d/limb.h"

namespace hw {

struct MotorBusConfig {
  /// What the drives speak (hw::MakeMotorProtocol): "mit" (T-Motor AK, CubeMars) or "odrive"
  /// (ODrive CANSimple, firmware 0.5).
  std::string protocol{"mit"};
  /// MIT: each motor's CAN id; ODrive: each axis's node id (0–63).
  std::array<int, sim2d::kNumJoints> can_id{1, 2, 3};
  /// The MIT firmware's CAN_MASTER.
  int master_can_id{0};
  /// ODrive: what each axis was configured with (axis.config.can.heartbeat_rate_ms, firmware
  /// default 100 ms; encoder_rate_ms and iq_rate_ms are motor.odrive_feedback_period_s).
  double odrive_heartbeat_rate_ms{100.0};
  /// ODrive: motor.config.torque_constant, 8.27/Kv (firmware default 0.04 N·m/A).
  double odrive_torque_constant_nm_per_a{0.04};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Choice("protocol", protocol, {"mit", "odrive"},
             "what the motors speak: mit (T-Motor AK, CubeMars) or odrive (ODrive CANSimple)");
    // A reply carries its motor's id in one byte.
    v.Field("can_id", can_id, "", Range::Closed(0, 255),
            "CAN id of each joint's motor (ODrive: the axis's node id, 0–63), J1 J2 J3");
    v.Field("master_can_id", master_can_id, "", Range::Closed(0, 0x7FF),
            "CAN id the motors reply to (MIT)");
    v.Field("odrive_heartbeat_rate_ms", odrive_heartbeat_rate_ms, "ms", Range::Closed(1, 10000),
            "ODrive: period of each axis's Heartbeat (axis.config.can.heartbeat_rate_ms)");
    v.Field("odrive_torque_constant_nm_per_a", odrive_torque_constant_nm_per_a, "N·m/A",
            Range::LeftOpen(0, 100),
            "ODrive: the motor's torque constant, 8.27/Kv (motor.config.torque_constant)");
  }
  /// CAN ids distinct and not the master id (MIT), node ids within 0–63 (ODrive).
  /// @throws base::RuleBroken.
  void Validate() const;
};

}  // namespace hw
