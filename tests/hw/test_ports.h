#pragma once
// Test helper: UDP bus pairs on 127.0.0.1 at randomised high ports, retried on collision so that
// parallel test runs do not fight over a port.

#include <memory>
#include <random>
#include <stdexcept>
#include <utility>

#include "hw/can_bus.h"
#include "hw/udp_bus.h"

namespace hw::testing {

inline std::mt19937_64& PortRng() {
  static std::mt19937_64 rng(std::random_device{}());
  return rng;
}

inline uint16_t RandomPort() {
  std::uniform_int_distribution<int> port(20000, 60999);
  return static_cast<uint16_t>(port(PortRng()));
}

struct UdpPair {
  std::unique_ptr<CanBus> a, b;
  uint16_t port_a = 0, port_b = 0;
};

/// Two UDP buses talking to each other over 127.0.0.1.
inline UdpPair MakeUdpPair() {
  constexpr int kAttempts = 50;
  for (int i = 0; i < kAttempts; ++i) {
    UdpPair pair;
    pair.port_a = RandomPort();
    pair.port_b = RandomPort();
    if (pair.port_a == pair.port_b) continue;
    try {
      pair.a = OpenUdpBus(pair.port_a, "127.0.0.1", pair.port_b);
      pair.b = OpenUdpBus(pair.port_b, "127.0.0.1", pair.port_a);
      return pair;
    } catch (const std::runtime_error&) {
      // port taken: try another pair
    }
  }
  throw std::runtime_error("no free UDP port pair on 127.0.0.1");
}

}  // namespace hw::testing
