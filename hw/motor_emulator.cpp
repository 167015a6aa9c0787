#include "hw/motor_emulator.h"

#include <algorithm>
#include <cmath>

#include "base/format.h"
#include "hw/realtime.h"

namespace hw {
namespace {

constexpr double kMsPerS = 1000.0;
// The longest reply delay the delay faults make (emulator.delay_ms's range).
constexpr double kMaxDelay_ms = 1000.0;

}  // namespace

MotorEmulator::MotorEmulator(const EmulatorConfig& config, const MotorBusConfig& bus,
                             sim2d::Plant& limb, std::unique_ptr<const MotorProtocol> protocol)
    : config_((base::Check(config, "emulator"), config)),
      bus_((base::Check(bus, "real"), bus)),
      limb_(limb),
      protocol_(protocol ? std::move(protocol) : MakeMotorProtocol(bus, limb.motor())),
      rng_(config.seed) {}

EmulatorCounters MotorEmulator::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

std::vector<WireEvent> MotorEmulator::wire() const {
  std::lock_guard lock(mutex_);
  return wire_;
}

std::array<sim2d::ImpedanceCommand, sim2d::kNumJoints> MotorEmulator::commands() const {
  std::lock_guard lock(mutex_);
  return commands_;
}

std::array<bool, sim2d::kNumJoints> MotorEmulator::motor_mode() const {
  std::lock_guard lock(mutex_);
  return motor_mode_;
}

sim2d::ImpedanceCommand MotorEmulator::LimpCommand(int joint) const {
  // The MIT law with zero gains makes no torque. ODrive's cascade has no such command (an idle
  // axis leaves its loop): there the command follows the joint, tick by tick, so that the
  // cascade's errors, and its torque, stay near zero.
  if (limb_.motor().law() != sim2d::MotorLaw::kOdriveCascade) return {};
  const sim2d::LimbState& s = limb_.state();
  return {s.q_rad[joint], s.omega_rad_s[joint], 0.0, 0.0, 0.0};
}

void MotorEmulator::GoLimp(int joint) {
  commands_[joint] = LimpCommand(joint);
  limb_.SetImpedance(joint, commands_[joint]);
  limp_[joint] = true;
}

std::optional<double> MotorEmulator::SecondsInto(double onset_s, int which, int joint,
                                                 Clock::time_point now) const {
  if (!seen_first_frame_ || (which != 0 && which != joint + 1)) return std::nullopt;
  const double since = std::chrono::duration<double>(now - first_frame_).count() - onset_s;
  if (since < 0) return std::nullopt;
  return since;
}

bool MotorEmulator::Unpowered(Clock::time_point now) const {
  return config_.powered_after_s > 0 &&
         std::chrono::duration<double>(now - *first_on_bus_).count() < config_.powered_after_s;
}

bool MotorEmulator::Silent(int joint, Clock::time_point now) const {
  return config_.silent_after_s > 0 &&
         SecondsInto(config_.silent_after_s, config_.silent_joint, joint, now).has_value();
}

void MotorEmulator::Run(CanBus& bus, const std::atomic<bool>& stop) {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(limb_.control_period_s()));
  {
    std::lock_guard lock(mutex_);
    for (int j = 0; j < sim2d::kNumJoints; ++j) {
      motor_mode_[j] = false;
      GoLimp(j);
    }
  }
  last_tick_ = Clock::now();
  Clock::time_point next_tick = last_tick_ + period;
  while (!stop.load(std::memory_order_acquire)) {
    Clock::time_point now = Clock::now();
    if (now >= next_tick) {
      std::lock_guard lock(mutex_);
      NoteLag(next_tick, now);
      // The limb rests where it was posed until the first frame: how long the emulator waited
      // for its peer does not change what the peer finds.
      if (seen_first_frame_) Tick(bus, now);
      next_tick += period;
      if (now - next_tick > period) {
        // Far behind real time (a loaded machine): skip ahead rather than race to catch up.
        ++counters_.late_ticks;
        next_tick = now + period;
      }
    }
    Clock::time_point wake = next_tick;
    {
      std::lock_guard lock(mutex_);
      // Replies held back by the delay fault go out when due, in order.
      auto due_end = std::stable_partition(pending_.begin(), pending_.end(),
                                           [&](const PendingReply& r) { return r.due <= now; });
      for (auto it = pending_.begin(); it != due_end; ++it) SendNow(bus, it->frame);
      pending_.erase(pending_.begin(), due_end);
      for (const PendingReply& r : pending_) wake = std::min(wake, r.due);
    }
    now = Clock::now();
    const std::optional<CanFrame> frame =
        bus.Receive(wake > now ? wake - now : Clock::duration::zero());
    if (frame) {
      std::lock_guard lock(mutex_);
      HandleFrame(bus, *frame, Clock::now());
    }
  }
}

void MotorEmulator::NoteLag(Clock::time_point due, Clock::time_point now) {
  const double lag_s = std::chrono::duration<double>(now - due).count();
  counters_.max_lag_s = std::max(counters_.max_lag_s, lag_s);
  if (lag_s * kMsPerS <= config_.lag_warn_ms) return;
  ++counters_.lagged_ticks;
  ++lags_unreported_;
  if (!lag_sink_ || (last_lag_report_ && now - *last_lag_report_ < std::chrono::seconds(1))) return;
  last_lag_report_ = now;
  lag_sink_("emulator ran " + base::FormatFixed(lag_s * kMsPerS, 1) +
            " ms behind the wall clock (" + std::to_string(lags_unreported_) +
            " tick(s) over emulator.lag_warn_ms = " + base::FormatFixed(config_.lag_warn_ms, 1) +
            " ms since the last report, longest " +
            base::FormatFixed(counters_.max_lag_s * kMsPerS, 1) +
            " ms): it did not get the CPU, so its replies and simulated limb were that late");
  lags_unreported_ = 0;
}

void MotorEmulator::Tick(CanBus& bus, Clock::time_point now) {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const double idle = std::chrono::duration<double>(now - last_command_[j]).count();
    if (motor_mode_[j] && !limp_[j] && idle > config_.limp_timeout_s) {
      GoLimp(j);
      ++counters_.limp_events;
    }
  }
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (limp_[j]) GoLimp(j);
  }
  limb_.Advance();
  last_tick_ = now;
  ++counters_.ticks;
  // Cyclic readings of the enabled motors and every drive's status, each on its own schedule
  // (every tick when the protocol names no period).
  auto due = [&](std::optional<Clock::time_point>& next, double period_s) {
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
    if (next && now < *next) return false;
    next = next && now - *next < period ? *next + period : now + period;
    return true;
  };
  const bool cyclic = protocol_->feedback_mode() == FeedbackMode::kCyclic;
  const double status_period_s = protocol_->status_period_s();
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (Silent(j, now)) continue;
    if (cyclic && motor_mode_[j] && due(next_reading_[j], protocol_->reading_period_s())) {
      Reply(bus, j, now);
    }
    if (status_period_s > 0 && due(next_status_[j], status_period_s)) {
      for (const CanFrame& frame :
           protocol_->EncodeStatus(j, ReadingNow(j, now), motor_mode_[j] && !limp_[j])) {
        Send(bus, j, frame, now);
      }
    }
  }
}

void MotorEmulator::HandleFrame(CanBus& bus, const CanFrame& frame, Clock::time_point now) {
  if (config_.record_wire) wire_.push_back(WireEvent{now, false, frame});
  ++counters_.frames_received;
  const MotorRequest request = protocol_->DecodeRequest(frame);
  if (request.kind == MotorRequest::Kind::kNone) {
    ++counters_.frames_ignored;
    return;
  }
  const int j = request.joint;
  // Unpowered, the motors hear nothing and their limb rests (it settled long before).
  if (!first_on_bus_) first_on_bus_ = now;
  if (Unpowered(now)) {
    ++counters_.unpowered;
    return;
  }
  if (!seen_first_frame_) {
    seen_first_frame_ = true;
    first_frame_ = now;
  }
  if (unit_(rng_) < config_.drop_probability) {
    ++counters_.dropped;
    return;
  }
  if (Silent(j, now)) {
    ++counters_.silenced;
    return;
  }
  switch (request.kind) {
    case MotorRequest::Kind::kNone:
    case MotorRequest::Kind::kMalformed:
      ++counters_.frames_ignored;
      return;
    case MotorRequest::Kind::kEnable:
      // The firmware starts motor mode with a zero command: limp until the first command.
      ++counters_.specials;
      motor_mode_[j] = true;
      GoLimp(j);
      last_command_[j] = now;
      break;
    case MotorRequest::Kind::kDisable:
      ++counters_.specials;
      motor_mode_[j] = false;
      GoLimp(j);
      break;
    case MotorRequest::Kind::kSetting:
      ++counters_.specials;
      break;
    case MotorRequest::Kind::kSetZero:
      ++counters_.specials;
      encoder_shift_rad_[j] = limb_.state().q_rad[j] - limb_.motor().zero_offset_rad[j];
      break;
    case MotorRequest::Kind::kCommand:
      if (!motor_mode_[j]) break;
      commands_[j] = request.command;
      // The command's position is in the motor's (possibly re-zeroed) encoder frame.
      commands_[j].p_ref_rad += encoder_shift_rad_[j];
      limb_.SetImpedance(j, commands_[j]);
      limp_[j] = false;
      last_command_[j] = now;
      ++counters_.commands_applied;
      break;
  }
  if (protocol_->feedback_mode() == FeedbackMode::kReplyPerCommand) Reply(bus, j, now);
}

MotorReading MotorEmulator::ReadingNow(int j, Clock::time_point now) const {
  const sim2d::LimbState& s = limb_.state();
  // The limb's state is from the last tick; extrapolate the angle to now, as a motor reading its
  // encoder between the simulator's steps would see it.
  const double since_tick =
      std::min(std::chrono::duration<double>(now - last_tick_).count(), limb_.control_period_s());
  double q = s.q_rad[j] + s.omega_rad_s[j] * since_tick;
  double temperature_c = config_.temperature_c;
  uint32_t error_code = 0;
  if (const auto faulty_s = SecondsInto(config_.fault_after_s, config_.fault_joint, j, now)) {
    q += config_.fault_drift_rad_s * *faulty_s;
    temperature_c += config_.fault_heating_c_per_s * *faulty_s;
    error_code = static_cast<uint32_t>(config_.fault_error_code);
  }
  MotorReading reading;
  reading.q_rad = q - encoder_shift_rad_[j];
  reading.omega_rad_s = s.omega_rad_s[j];
  reading.tau_nm = s.tau_nm[j];
  if (config_.long_replies) {
    // The reply's signed byte holds −128…127 °C.
    reading.temperature_c = static_cast<int>(std::lround(std::clamp(temperature_c, -128.0, 127.0)));
    reading.fault_code = error_code;
  }
  return reading;
}

void MotorEmulator::Reply(CanBus& bus, int j, Clock::time_point now) {
  for (const CanFrame& frame : protocol_->EncodeReading(j, ReadingNow(j, now))) {
    Send(bus, j, frame, now);
  }
}

double MotorEmulator::DelayMs(int j, Clock::time_point now) const {
  const auto faulty_s = SecondsInto(config_.fault_after_s, config_.fault_joint, j, now);
  if (!faulty_s) return config_.delay_ms;
  return std::min(config_.delay_ms + config_.fault_delay_growth_ms_per_s * *faulty_s, kMaxDelay_ms);
}

void MotorEmulator::Send(CanBus& bus, int j, CanFrame frame, Clock::time_point now) {
  if (unit_(rng_) < config_.garble_probability) {
    protocol_->Garble(&frame, rng_);
    ++counters_.garbled;
  }
  const double delay_ms = DelayMs(j, now);
  if (delay_ms > 0) {
    const auto delay = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(delay_ms / kMsPerS));
    pending_.push_back(PendingReply{now + delay, frame});
  } else {
    SendNow(bus, frame);
  }
}

void MotorEmulator::SendNow(CanBus& bus, const CanFrame& frame) {
  bus.Send(frame);
  if (config_.record_wire) wire_.push_back(WireEvent{Clock::now(), true, frame});
  ++counters_.replies_sent;
}

EmulatorThread::EmulatorThread(MotorEmulator& emulator, CanBus& bus, int realtime_priority)
    : thread_([this, &emulator, &bus, realtime_priority] {
        std::string scheduling = "default";
        if (realtime_priority > 0) {
          const std::string failed = RequestRealtimeScheduling(realtime_priority, false);
          scheduling = failed.empty() ? "SCHED_FIFO " + std::to_string(realtime_priority) : failed;
        }
        {
          std::lock_guard lock(mutex_);
          scheduling_ = scheduling;
        }
        try {
          emulator.Run(bus, stop_);
        } catch (...) {
          error_ = std::current_exception();
        }
      }) {}

EmulatorThread::~EmulatorThread() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

std::string EmulatorThread::scheduling() const {
  std::lock_guard lock(mutex_);
  return scheduling_;
}

void EmulatorThread::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

sim2d::SimConfig EmulatorSimConfig(const sim2d::SimConfig& sim) {
  sim2d::SimConfig ticks = sim;
  ticks.control_period_s = sim.control_period_s / sim.substeps;
  ticks.settle_steps = sim.settle_steps * sim.substeps;
  ticks.substeps = 1;
  return ticks;
}

DryRunBus::DryRunBus(const EmulatorConfig& config, const MotorBusConfig& bus, sim2d::Plant& sim,
                     CanLog& out, MotorEmulator::LagSink lag_sink)
    : name_("dry-run:" + out.interface_name()) {
  auto [limb_end, motor_end] = MakeMemoryBusPair();
  motor_end_ = std::move(motor_end);
  printed_ = std::make_unique<LoggingBus>(std::move(limb_end), out, /*log_received=*/false);
  emulator_ = std::make_unique<MotorEmulator>(config, bus, sim);
  emulator_->SetLagSink(std::move(lag_sink));
  thread_ = std::make_unique<EmulatorThread>(*emulator_, *motor_end_, config.realtime_priority);
}

DryRunBus::~DryRunBus() {
  thread_.reset();
}

}  // namespace hw
