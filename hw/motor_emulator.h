#pragma once
/// The motor emulator (docs/design.md §8): three MIT motors on a bus whose shafts are a simulated
/// limb's joints. Each command frame, decoded over the limb's motor ranges, puts its joint under
/// the motor's law τ = kp(p − θ) + kd(v − ω) + τff (SimLimb::SetImpedance: the motor section's
/// model, saturation, rotor inertia and friction included, as in training); every frame addressed
/// to a motor is answered at once with its position, speed and torque, quantised on the wire; a
/// motor with no command for limp_timeout_s goes limp (zero torque) as the firmware does. The
/// simulated limb advances in real time, one of its control periods per tick (EmulatorSimConfig:
/// the simulation's sub-step), from the first frame on (it rests where it was posed until then).
/// Faults on request: dropped, delayed and garbled frames, motors that fall silent, and a motor
/// that reports an error code, a changing temperature or a drifting angle.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "base/fields.h"
#include "hw/can_bus.h"
#include "hw/can_log.h"
#include "hw/emulator_config.h"
#include "hw/mit_protocol.h"
#include "hw/motor_bus.h"
#include "sim2d/sim_limb.h"

namespace hw {

/// What the emulator has counted.
struct EmulatorCounters {
  uint64_t frames_received{0};   ///< frames read from the bus
  uint64_t frames_ignored{0};    ///< not for any motor, or not 8 bytes
  uint64_t commands_applied{0};  ///< MIT commands applied to a joint
  uint64_t specials{0};          ///< enter/exit/zero frames handled
  uint64_t replies_sent{0};      ///< replies put on the bus
  uint64_t dropped{0};           ///< frames dropped by the drop fault
  uint64_t garbled{0};           ///< replies corrupted by the garble fault
  uint64_t silenced{0};          ///< frames ignored because the motor fell silent
  uint64_t limp_events{0};       ///< times a motor went limp for want of commands
  uint64_t ticks{0};             ///< simulated control steps
  uint64_t late_ticks{0};        ///< ticks more than a period behind real time (schedule reset)
};

/// One frame on the emulator's side of the wire.
struct WireEvent {
  std::chrono::steady_clock::time_point time;
  bool sent{false};  ///< true: the emulator sent it; false: it received it
  CanFrame frame;
};

class MotorEmulator {
 public:
  /// `limb` is the simulated limb; the caller poses it (Reset) first, and must not touch it while
  /// Run runs. @throws base::InvalidField for a bad config.
  MotorEmulator(const EmulatorConfig& config, const MotorBusConfig& bus, sim2d::SimLimb& limb);

  /// Answers frames on `bus` and advances the limb in real time until `stop` is set (checked at
  /// least once per control period). The motors start outside motor mode, limp.
  void Run(CanBus& bus, const std::atomic<bool>& stop);

  /// Thread-safe copies, readable while Run runs.
  EmulatorCounters counters() const;
  std::vector<WireEvent> wire() const;
  /// The joint-side command each motor is under (zero gains when limp).
  std::array<sim2d::ImpedanceCommand, sim2d::kNumJoints> commands() const;
  /// Whether each motor is in motor mode.
  std::array<bool, sim2d::kNumJoints> motor_mode() const;

  const EmulatorConfig& config() const { return config_; }
  const MotorBusConfig& bus() const { return bus_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct PendingReply {
    Clock::time_point due;
    CanFrame frame;
  };

  void HandleFrame(CanBus& bus, const CanFrame& frame, Clock::time_point now);
  void Reply(CanBus& bus, int joint, Clock::time_point now);
  void SendNow(CanBus& bus, const CanFrame& frame);
  void Tick(Clock::time_point now);
  void GoLimp(int joint);
  void Garble(CanFrame* frame);
  // Seconds since `onset_s` after the first frame, if that time has come and `which` (1–3, or 0
  // for every joint) names `joint`.
  std::optional<double> SecondsInto(double onset_s, int which, int joint,
                                    Clock::time_point now) const;
  bool Silent(int joint, Clock::time_point now) const;

  EmulatorConfig config_;
  MotorBusConfig bus_;
  sim2d::SimLimb& limb_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};

  mutable std::mutex mutex_;  // guards the members below that the accessors copy
  EmulatorCounters counters_;
  std::vector<WireEvent> wire_;
  std::array<sim2d::ImpedanceCommand, sim2d::kNumJoints> commands_{};
  std::array<bool, sim2d::kNumJoints> motor_mode_{};

  std::array<Clock::time_point, sim2d::kNumJoints> last_command_{};
  std::array<bool, sim2d::kNumJoints> limp_{};
  std::array<double, sim2d::kNumJoints> encoder_zero_rad_{};  // set by "set zero", motor side
  bool seen_first_frame_{false};
  Clock::time_point first_frame_{};
  Clock::time_point last_tick_{};
  std::vector<PendingReply> pending_;
};

/// The simulation an emulator's limb runs: one sub-step per control period, so that a tick is the
/// simulation's own sub-step (1 ms by default) and a reply is at most that old.
sim2d::SimConfig EmulatorSimConfig(const sim2d::SimConfig& sim);

/// Runs a MotorEmulator on its own thread until destroyed (or Stop). For tests and dry runs.
class EmulatorThread {
 public:
  /// With realtime_priority in 1–99 the thread asks for SCHED_FIFO (RequestRealtimeScheduling,
  /// memory not locked) and runs on under the default scheduler if refused.
  EmulatorThread(MotorEmulator& emulator, CanBus& bus, int realtime_priority = 0);
  ~EmulatorThread();
  EmulatorThread(const EmulatorThread&) = delete;
  EmulatorThread& operator=(const EmulatorThread&) = delete;
  /// Stops and joins; rethrows what Run threw, if anything.
  void Stop();

 private:
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;
  std::thread thread_;
};

/// The bus of a dry run (`gaitlab real --dry-run`): a dry run cannot read a limb, so CanLimb talks
/// to motors emulated on a simulated limb, in process, and every frame CanLimb sends is written to
/// `out` in candump's log format. Owns the in-memory bus pair, the emulator and its thread.
///
///     auto out = CanLog::OnDescriptor(STDOUT_FILENO, "can0");
///     DryRunBus bus(emulator_config, bus_ids, sim_limb, *out);
///     CanLimb limb(can_limb_config, model, bus);  // then Reset, Command, Advance as on the limb
class DryRunBus final : public CanBus {
 public:
  /// `sim` and `out` must outlive this bus; the caller poses `sim` (Reset) first and leaves it
  /// alone after.
  DryRunBus(const EmulatorConfig& config, const MotorBusConfig& bus, sim2d::SimLimb& sim,
            CanLog& out);
  ~DryRunBus() override;

  bool Send(const CanFrame& frame) override { return printed_->Send(frame); }
  bool SendBatch(std::span<const CanFrame> frames) override { return printed_->SendBatch(frames); }
  std::optional<CanFrame> Receive(std::chrono::nanoseconds timeout) override {
    return printed_->Receive(timeout);
  }
  BusState state() const override { return printed_->state(); }
  const BusCounters& counters() const override { return printed_->counters(); }
  const std::string& last_error() const override { return printed_->last_error(); }
  const std::string& name() const override { return name_; }
  std::vector<RawWrite> PrepareRawWrites(std::span<const CanFrame> frames) const override {
    return printed_->PrepareRawWrites(frames);
  }
  const MotorEmulator& emulator() const { return *emulator_; }

 private:
  std::unique_ptr<CanBus> motor_end_;
  std::unique_ptr<LoggingBus> printed_;
  std::unique_ptr<MotorEmulator> emulator_;
  std::unique_ptr<EmulatorThread> thread_;  // last: stops first
  std::string name_;
};

}  // namespace hw
