#pragma once
/// The SocketCAN transport (docs/design.md §8): a raw PF_CAN socket on one interface.

#include <memory>
#include <string>

#include "hw/can_bus.h"

namespace hw {

/// A raw SocketCAN socket bound to `interface_name`, error frames enabled, non-blocking reads.
/// @throws std::runtime_error as OpenBus.
std::unique_ptr<CanBus> OpenSocketCanBus(const std::string& interface_name);

}  // namespace hw
