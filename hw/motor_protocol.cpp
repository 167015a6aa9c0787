#include "hw/motor_protocol.h"

#include "hw/mit_protocol.h"
#include "hw/odrive_protocol.h"

namespace hw {

std::unique_ptr<MotorProtocol> MakeMotorProtocol(const MotorBusConfig& bus,
                                                 const sim2d::MotorConfig& motor) {
  // One line per protocol: real.protocol picks among them.
  if (bus.protocol == "odrive") return std::make_unique<OdriveProtocol>(bus, motor);
  return std::make_unique<MitProtocol>(bus, motor);
}

}  // namespace hw
