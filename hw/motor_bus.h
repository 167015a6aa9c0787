#pragma once
/// How the three motors hang on the CAN bus (docs/design.md §8): their ids and the id they answer
/// to. Keys of the experiment file's `real` section; the emulator answers on the same ids. How
/// each motor turns its joint (direction, gear ratio, zero offset) and its protocol ranges are the
/// motor section's (sim2d::MotorConfig), shared with the simulation.

#include <array>

#include "base/fields.h"
#include "sim2d/limb.h"

namespace hw {

struct MotorBusConfig {
  std::array<int, sim2d::kNumJoints> can_id{1, 2, 3};
  /// The MIT firmware's CAN_MASTER.
  int master_can_id{0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    // A reply carries its motor's id in one byte.
    v.Field("can_id", can_id, "", Range::Closed(1, 255), "CAN id of each joint's motor, J1 J2 J3");
    v.Field("master_can_id", master_can_id, "", Range::Closed(0, 0x7FF),
            "CAN id the motors reply to");
  }
  /// CAN ids distinct and not the master id. @throws base::RuleBroken.
  void Validate() const;
};

}  // namespace hw
