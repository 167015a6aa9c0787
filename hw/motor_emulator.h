#pragma once
/// The motor emulator (docs/design.md §8): three motors on a bus whose shafts are a simulated
/// limb's joints, speaking the motors' protocol (hw::MotorProtocol, MIT by default). Each command
/// frame, decoded by the protocol, puts its joint under the motor's law τ = kp(p − θ) + kd(v − ω) +
/// τff (sim2d::Plant::SetImpedance: the motor section's model, saturation, rotor inertia and
/// friction included, as in training); a protocol that replies per command has every frame
/// addressed to a motor answered at once with its position, speed and torque, quantised on the
/// wire, and one with cyclic feedback has every enabled motor report them each tick (or at the
/// protocol's reading period), and every drive its status at the protocol's status period (ODrive's
/// heartbeat, the fault code and temperature faults in it); a motor with
/// no command for limp_timeout_s goes limp (zero torque) as the firmware does. The simulated limb
/// advances in real time, one of its control periods per tick (EmulatorSimConfig: the simulation's
/// sub-step), from the first frame on (it rests where it was posed until then). Faults on request:
/// dropped, delayed and garbled frames, motors that fall silent, and a motor that reports an error
/// code, a changing temperature or a drifting angle.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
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
#include "hw/motor_bus.h"
#include "hw/motor_protocol.h"
#include "sim2d/plant.h"
#include "sim2d/sim_config.h"

namespace hw {

/// What the emulator has counted.
struct EmulatorCounters {
  uint64_t frames_received{0};   ///< frames read from the bus
  uint64_t frames_ignored{0};    ///< not for any motor, or not 8 bytes
  uint64_t commands_applied{0};  ///< commands applied to a joint
  uint64_t specials{0};          ///< enable/disable/zero frames and settings handled
  uint64_t replies_sent{0};      ///< replies (readings, status frames) put on the bus
  uint64_t dropped{0};           ///< frames dropped by the drop fault
  uint64_t garbled{0};           ///< replies corrupted by the garble fault
  uint64_t silenced{0};          ///< frames ignored because the motor fell silent
  uint64_t unpowered{0};         ///< frames ignored before the motors were powered up
  uint64_t limp_events{0};       ///< times a motor went limp for want of commands
  uint64_t ticks{0};             ///< simulated control steps
  uint64_t late_ticks{0};        ///< ticks more than a period behind real time (schedule reset)
  uint64_t lagged_ticks{0};      ///< ticks later than lag_warn_ms behind the wall clock
  double max_lag_s{0.0};         ///< how late the latest tick ran behind the wall clock, at most
};

/// One frame on the emulator's side of the wire.
struct WireEvent {
  std::chrono::steady_clock::time_point time;
  bool sent{false};  ///< true: the emulator sent it; false: it received it
  CanFrame frame;
};

class MotorEmulator {
 public:
  /// Where lag reports go, one line each (by default they are only counted).
  using LagSink = std::function<void(const std::string&)>;

  /// `limb` is the simulated limb; the caller poses it (Reset) first, and must not touch it while
  /// Run runs. `protocol` is what the motors speak (default: MakeMotorProtocol(bus,
  /// limb.motor())). @throws base::InvalidField for a bad config.
  MotorEmulator(const EmulatorConfig& config, const MotorBusConfig& bus, sim2d::Plant& limb,
                std::unique_ptr<const MotorProtocol> protocol = nullptr);

  /// Answers frames on `bus` and advances the limb in real time until `stop` is set (checked at
  /// least once per control period). The motors start outside motor mode, limp.
  void Run(CanBus& bus, const std::atomic<bool>& stop);

  /// Sends a line to `sink` for each tick later than lag_warn_ms, at most once a second. Call
  /// before Run.
  void SetLagSink(LagSink sink) { lag_sink_ = std::move(sink); }

  /// Thread-safe copies, readable while Run runs.
  EmulatorCounters counters() const;
  std::vector<WireEvent> wire() const;
  /// The joint-side command each motor is under (when limp: zero gains, or for ODrive's cascade
  /// the joint's own angle and speed at the last tick).
  std::array<sim2d::ImpedanceCommand, sim2d::kNumJoints> commands() const;
  /// Whether each motor is in motor mode.
  std::array<bool, sim2d::kNumJoints> motor_mode() const;

  const EmulatorConfig& config() const { return config_; }
  const MotorBusConfig& bus() const { return bus_; }
  const MotorProtocol& protocol() const { return *protocol_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct PendingReply {
    Clock::time_point due;
    CanFrame frame;
  };

  void HandleFrame(CanBus& bus, const CanFrame& frame, Clock::time_point now);
  // The reading `joint`'s motor reports at `now`, faults included.
  MotorReading ReadingNow(int joint, Clock::time_point now) const;
  // Sends `joint`'s reading.
  void Reply(CanBus& bus, int joint, Clock::time_point now);
  // How late `joint`'s frames go out at `now`, ms (the delay faults).
  double DelayMs(int joint, Clock::time_point now) const;
  // Sends a frame of `joint`'s through the garble and delay faults.
  void Send(CanBus& bus, int joint, CanFrame frame, Clock::time_point now);
  void SendNow(CanBus& bus, const CanFrame& frame);
  void Tick(CanBus& bus, Clock::time_point now);
  // What a limp motor is under: zero gains, or (ODrive's cascade) the joint's own state.
  sim2d::ImpedanceCommand LimpCommand(int joint) const;
  void GoLimp(int joint);
  // Seconds since `onset_s` after the first frame, if that time has come and `which` (1–3, or 0
  // for every joint) names `joint`.
  std::optional<double> SecondsInto(double onset_s, int which, int joint,
                                    Clock::time_point now) const;
  bool Silent(int joint, Clock::time_point now) const;
  // Before emulator.powered_after_s: the motors hear nothing.
  bool Unpowered(Clock::time_point now) const;
  // A tick due at `due` ran at `now`: counts and reports the lag.
  void NoteLag(Clock::time_point due, Clock::time_point now);

  EmulatorConfig config_;
  MotorBusConfig bus_;
  sim2d::Plant& limb_;
  std::unique_ptr<const MotorProtocol> protocol_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};

  mutable std::mutex mutex_;  // guards the members below that the accessors copy
  EmulatorCounters counters_;
  std::vector<WireEvent> wire_;
  std::array<sim2d::ImpedanceCommand, sim2d::kNumJoints> commands_{};
  std::array<bool, sim2d::kNumJoints> motor_mode_{};

  std::array<Clock::time_point, sim2d::kNumJoints> last_command_{};
  std::array<bool, sim2d::kNumJoints> limp_{};
  // Set by "set zero": the joint angle the motor reads as its mounting's zero offset, less that
  // offset (what the re-zeroed encoder subtracts, joint side).
  std::array<double, sim2d::kNumJoints> encoder_shift_rad_{};
  // The first frame addressed to a motor, powered or not.
  std::optional<Clock::time_point> first_on_bus_;
  bool seen_first_frame_{false};
  Clock::time_point first_frame_{};
  Clock::time_point last_tick_{};
  std::vector<PendingReply> pending_;
  // When each motor's next cyclic reading and its drive's next status are due (cyclic protocols).
  std::array<std::optional<Clock::time_point>, sim2d::kNumJoints> next_reading_{};
  std::array<std::optional<Clock::time_point>, sim2d::kNumJoints> next_status_{};
  LagSink lag_sink_;
  std::optional<Clock::time_point> last_lag_report_;
  uint64_t lags_unreported_{0};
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
  /// What the thread runs under: "default", "SCHED_FIFO N", or why FIFO was refused; "" until
  /// the thread asked.
  std::string scheduling() const;

 private:
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::string scheduling_;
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
  /// alone after. The emulated motors speak MakeMotorProtocol(bus, sim.motor()), on a thread
  /// under config.realtime_priority; their lag reports go to `lag_sink`.
  DryRunBus(const EmulatorConfig& config, const MotorBusConfig& bus, sim2d::Plant& sim, CanLog& out,
            MotorEmulator::LagSink lag_sink = nullptr);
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
  /// What the emulator's thread runs under (EmulatorThread::scheduling).
  std::string emulator_scheduling() const { return thread_->scheduling(); }

 private:
  std::unique_ptr<CanBus> motor_end_;
  std::unique_ptr<LoggingBus> printed_;
  std::unique_ptr<MotorEmulator> emulator_;
  std::unique_ptr<EmulatorThread> thread_;  // last: stops first
  std::string name_;
};

}  // namespace hw
