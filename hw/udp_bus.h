#pragma once
/// The UDP transport (docs/design.md §8): CAN frames in cannelloni's datagram format.

#include <cstdint>
#include <memory>
#include <string>

#include "hw/can_bus.h"

namespace hw {

/// A UDP socket bound to `local_port` (on 127.0.0.1 when `host` is a loopback address, else on all
/// addresses) that exchanges cannelloni datagrams with host:remote_port. A datagram from any other
/// address or port is counted in foreign_datagrams and dropped.
/// @throws std::invalid_argument for a host that is not a numeric IPv4 address or `localhost`;
///   std::runtime_error when the socket cannot be bound.
std::unique_ptr<CanBus> OpenUdpBus(uint16_t local_port, const std::string& host,
                                   uint16_t remote_port);

}  // namespace hw
