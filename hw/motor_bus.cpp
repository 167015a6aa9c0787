#include "hw/motor_bus.h"

namespace hw {

void MotorBusConfig::Validate() const {
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    for (int k = 0; k < i; ++k) {
      base::Require(can_id[i] != can_id[k], can_id[i], "unique among the joints (also {})",
                    can_id[k]);
    }
    if (protocol == "odrive") {
      // CANSimple's id holds the node id in its upper 6 bits.
      base::Require(can_id[i] <= 63, can_id[i], "an ODrive node id, at most 63");
    } else {
      base::Require(can_id[i] >= 1, can_id[i], "at least 1");
      base::Require(can_id[i] != master_can_id, can_id[i], "different from {}", master_can_id);
    }
  }
}

}  // namespace hw
