#pragma once
// Test helper: a simulated limb (the test plant: hw's tests link no physics engine) behind a
// MotorEmulator on its own thread, joined to the test's CanLimb by a UDP pair on 127.0.0.1 (or an
// in-memory pair).

#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <numbers>
#include <thread>

#include "hw/can_bus.h"
#include "hw/can_limb.h"
#include "hw/motor_emulator.h"
#include "hw/realtime.h"

#include "tests/hw/test_ports.h"
#include "tests/hw/test_protocol.h"
#include "tests/sim2d/joint_plant.h"

namespace hw::testing {

// Names every limb and emulator test uses (the tests live in hw::testing too).
using sim2d::JointVector;
using Clock = std::chrono::steady_clock;

inline constexpr double kDeg = std::numbers::pi / 180.0;

/// A pose with the foot well clear of the ground (endpoint 37 mm up), inside every soft limit.
inline sim2d::JointVector ClearPose() {
  return sim2d::JointVector(45, -90, 45) * kDeg;
}

/// SCHED_FIFO priority of the test's control loops and emulator threads where the container allows
/// it: on this shared 2-core machine the default scheduler wakes a 100 Hz loop up to 10 ms late,
/// which the fault tests would read as lost replies. Each thread sleeps ~99 % of the time.
inline constexpr int kTestRealtimePriority = 10;

/// Runs `body` on a thread under SCHED_FIFO (or the default scheduler where refused) and waits
/// for it; an exception thrown by `body` is rethrown here.
template <typename Body>
void RunRealtime(Body&& body) {
  std::exception_ptr error;
  std::thread loop([&] {
    RequestRealtimeScheduling(kTestRealtimePriority, /*lock_memory=*/false);
    try {
      body();
    } catch (...) {
      error = std::current_exception();
    }
  });
  loop.join();
  if (error) std::rethrow_exception(error);
}

struct Rig {
  enum class Transport { kUdp, kMemory };

  /// The emulated motors sit on `mount` and speak `protocol`; the simulated limb quantises through
  /// the same protocol's wire.
  explicit Rig(EmulatorConfig config, Transport transport = Transport::kUdp,
               const sim2d::JointVector& start = ClearPose(),
               int realtime_priority = kTestRealtimePriority, const MotorBusConfig& mount = {},
               ProtocolKind protocol = ProtocolKind::kMit)
      : sim(sim2d::SimConfig{}, sim2d::LimbConfig{}, sim2d::LoadConfig{}, sim2d::TerrainConfig{},
            MotorFor(protocol), MakeProtocol(protocol, mount, MotorFor(protocol))),
        kind(protocol) {
    sim.Reset(start);
    config.record_wire = true;
    emulator = std::make_unique<MotorEmulator>(config, mount, sim,
                                               MakeProtocol(protocol, mount, sim.motor()));
    if (transport == Transport::kUdp) {
      UdpPair pair = MakeUdpPair();
      limb_bus = std::move(pair.a);
      motor_bus = std::move(pair.b);
    } else {
      auto [a, b] = MakeMemoryBusPair();
      limb_bus = std::move(a);
      motor_bus = std::move(b);
    }
    thread = std::make_unique<EmulatorThread>(*emulator, *motor_bus, realtime_priority);
  }

  /// Stops the emulator (then the simulated limb may be read), after a pause that lets it handle
  /// the frames still in flight.
  void StopEmulator(bool drain = true) {
    constexpr auto kDrain = std::chrono::milliseconds(30);
    if (thread && drain) std::this_thread::sleep_for(kDrain);
    thread.reset();
  }

  /// The protocol for the limb's side, on the default bus and the protocol's motors (MotorFor).
  std::unique_ptr<const MotorProtocol> LimbProtocol() const { return MakeProtocol(kind); }

  sim2d::testing::JointPlant sim;
  ProtocolKind kind;
  std::unique_ptr<MotorEmulator> emulator;
  std::unique_ptr<CanBus> limb_bus, motor_bus;
  std::unique_ptr<EmulatorThread> thread;  // last: stops first
};

inline void PrintTiming(const char* what, const CanLimb& limb) {
  const Percentiles j = limb.timing().jitter_s();
  const Percentiles l = limb.timing().latency_s();
  std::printf(
      "[timing] %s: jitter p50/p95/p99/max = %.0f/%.0f/%.0f/%.0f us (n=%zu); latency "
      "p50/p95/p99/max = %.0f/%.0f/%.0f/%.0f us (n=%zu)\n",
      what, j.p50 * 1e6, j.p95 * 1e6, j.p99 * 1e6, j.max * 1e6, j.count, l.p50 * 1e6, l.p95 * 1e6,
      l.p99 * 1e6, l.max * 1e6, l.count);
}

}  // namespace hw::testing
