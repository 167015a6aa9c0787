#include "sim2d/wire_model.h"

#include <utility>

#include "base/demand.h"

namespace sim2d {
namespace {

class Identity final : public WireModel {
 public:
  ImpedanceCommand CommandOverTheWire(const MotorConfig&, int,
                                      const ImpedanceCommand& command) const override {
    return command;
  }
  JointReading ReadingOverTheWire(const MotorConfig&, int,
                                  const JointReading& truth) const override {
    return truth;
  }
};

}  // namespace

std::shared_ptr<const WireModel> NoWire() {
  static const std::shared_ptr<const WireModel> identity = std::make_shared<Identity>();
  return identity;
}

std::shared_ptr<const WireModel> PlantWire(const MotorConfig& motor,
                                           std::shared_ptr<const WireModel> wire) {
  GAITLAB_DEMAND(wire != nullptr);
  return motor.quantize ? std::move(wire) : NoWire();
}

}  // namespace sim2d
