#include "hw/motor_protocol.h"

#include "hw/mit_protocol.h"

namespace hw {

std::unique_ptr<MotorProtocol> MakeMotorProtocol(const MotorBusConfig& bus,
                                                 const sim2d::MotorConfig& motor) {
  // One line per protocol; issue 27's real.protocol key picks among them.
  return std::make_unique<MitProtocol>(bus, motor);
}

}  // namespace hw
