#include "hw/motor_emulator.h"

#include <algorithm>
#include <cmath>

#include "hw/realtime.h"

namespace hw {
namespace {

constexpr double kMsPerS = 1000.0;
// A garbled reply gets one of: a flipped payload bit, a cut length, a wrong motor id.
constexpr int kGarbleModes = 3;
constexpr uint8_t kWrongIdBit = 0x80;  // motor ids are < 128 in practice, so this names no motor
constexpr int kBitsPerByte = 8;

}  // namespace

MotorEmulator::MotorEmulator(const EmulatorConfig& config, const MotorBusConfig& bus,
                             sim2d::SimLimb& limb)
    : config_((base::Check(config, "emulator"), config)),
      bus_((base::Check(bus, "real"), bus)),
      limb_(limb),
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

void MotorEmulator::GoLimp(int joint) {
  commands_[joint] = sim2d::ImpedanceCommand{};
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
      // The limb rests where it was posed until the first frame: how long the emulator waited
      // for its peer does not change what the peer finds.
      if (seen_first_frame_) Tick(now);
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

void MotorEmulator::Tick(Clock::time_point now) {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const double idle = std::chrono::duration<double>(now - last_command_[j]).count();
    if (motor_mode_[j] && !limp_[j] && idle > config_.limp_timeout_s) {
      GoLimp(j);
      ++counters_.limp_events;
    }
  }
  limb_.Advance();
  last_tick_ = now;
  ++counters_.ticks;
}

void MotorEmulator::HandleFrame(CanBus& bus, const CanFrame& frame, Clock::time_point now) {
  if (config_.record_wire) wire_.push_back(WireEvent{now, false, frame});
  ++counters_.frames_received;
  if (frame.error() || frame.remote() || frame.extended() || frame.fd) {
    ++counters_.frames_ignored;
    return;
  }
  int j = 0;
  while (j < sim2d::kNumJoints && static_cast<uint32_t>(bus_.can_id[j]) != frame.can_id()) ++j;
  if (j == sim2d::kNumJoints) {
    ++counters_.frames_ignored;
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
  if (frame.len != kMitCommandLen) {
    ++counters_.frames_ignored;
    return;
  }
  const sim2d::JointMount joint = limb_.motor().mount(j);
  const std::span<const uint8_t> data(frame.data.data(), kMitCommandLen);
  if (const std::optional<MitSpecial> special = ClassifySpecial(data)) {
    ++counters_.specials;
    switch (*special) {
      case MitSpecial::kEnterMotorMode:
        // The firmware starts motor mode with a zero command: limp until the first command.
        motor_mode_[j] = true;
        GoLimp(j);
        last_command_[j] = now;
        break;
      case MitSpecial::kExitMotorMode:
        motor_mode_[j] = false;
        GoLimp(j);
        break;
      case MitSpecial::kSetZero:
        encoder_zero_rad_[j] = sim2d::MotorPositionFromJoint(joint, limb_.state().q_rad[j]);
        break;
    }
  } else if (motor_mode_[j]) {
    sim2d::MitCommand command = UnpackCommand(data, limb_.motor().ranges);
    // The command's position is in the motor's (possibly re-zeroed) encoder frame.
    command.p_rad += encoder_zero_rad_[j];
    commands_[j] = sim2d::JointCommandFromMotor(joint, command);
    limb_.SetImpedance(j, commands_[j]);
    limp_[j] = false;
    last_command_[j] = now;
    ++counters_.commands_applied;
  }
  Reply(bus, j, now);
}

void MotorEmulator::Reply(CanBus& bus, int j, Clock::time_point now) {
  const sim2d::JointMount joint = limb_.motor().mount(j);
  const sim2d::LimbState& s = limb_.state();
  // The limb's state is from the last tick; extrapolate the angle to now, as a motor reading its
  // encoder between the simulator's steps would see it.
  const double since_tick =
      std::min(std::chrono::duration<double>(now - last_tick_).count(), limb_.control_period_s());
  double q = s.q_rad[j] + s.omega_rad_s[j] * since_tick;
  double temperature_c = config_.temperature_c;
  uint8_t error_code = 0;
  if (const auto faulty_s = SecondsInto(config_.fault_after_s, config_.fault_joint, j, now)) {
    q += config_.fault_drift_rad_s * *faulty_s;
    temperature_c += config_.fault_heating_c_per_s * *faulty_s;
    error_code = static_cast<uint8_t>(config_.fault_error_code);
  }
  MitReply reply;
  reply.motor_id = static_cast<uint8_t>(bus_.can_id[j]);
  reply.p_rad = sim2d::MotorPositionFromJoint(joint, q) - encoder_zero_rad_[j];
  reply.v_rad_s = joint.direction * joint.gear_ratio * s.omega_rad_s[j];
  reply.tau_nm = joint.direction * s.tau_nm[j] / joint.gear_ratio;
  // The reply's signed byte holds −128…127 °C.
  reply.temperature_c = static_cast<int>(std::lround(std::clamp(temperature_c, -128.0, 127.0)));
  reply.error_code = error_code;
  CanFrame frame;
  frame.id = static_cast<uint32_t>(bus_.master_can_id);
  frame.len = static_cast<uint8_t>(
      PackReply(reply, limb_.motor().ranges, config_.long_replies,
                std::span<uint8_t, kMitLongReplyLen>(frame.data.data(), kMitLongReplyLen)));
  if (unit_(rng_) < config_.garble_probability) {
    Garble(&frame);
    ++counters_.garbled;
  }
  if (config_.delay_ms > 0) {
    const auto delay = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(config_.delay_ms / kMsPerS));
    pending_.push_back(PendingReply{now + delay, frame});
  } else {
    SendNow(bus, frame);
  }
}

void MotorEmulator::Garble(CanFrame* frame) {
  switch (static_cast<int>(rng_() % kGarbleModes)) {
    case 0: {  // one flipped bit in the position, speed or torque bytes
      const int bit = static_cast<int>(rng_() % ((kMitReplyLen - 1) * kBitsPerByte));
      frame->data[1 + bit / kBitsPerByte] ^= static_cast<uint8_t>(1u << (bit % kBitsPerByte));
      break;
    }
    case 1:  // cut short
      frame->len = static_cast<uint8_t>(rng_() % kMitReplyLen);
      std::fill(frame->data.begin() + frame->len, frame->data.end(), 0);
      break;
    default:  // the wrong motor id
      frame->data[0] ^= kWrongIdBit;
      break;
  }
}

void MotorEmulator::SendNow(CanBus& bus, const CanFrame& frame) {
  bus.Send(frame);
  if (config_.record_wire) wire_.push_back(WireEvent{Clock::now(), true, frame});
  ++counters_.replies_sent;
}

EmulatorThread::EmulatorThread(MotorEmulator& emulator, CanBus& bus, int realtime_priority)
    : thread_([this, &emulator, &bus, realtime_priority] {
        if (realtime_priority > 0) RequestRealtimeScheduling(realtime_priority, false);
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

DryRunBus::DryRunBus(const EmulatorConfig& config, const MotorBusConfig& bus, sim2d::SimLimb& sim,
                     CanLog& out)
    : name_("dry-run:" + out.interface_name()) {
  auto [limb_end, motor_end] = MakeMemoryBusPair();
  motor_end_ = std::move(motor_end);
  printed_ = std::make_unique<LoggingBus>(std::move(limb_end), out, /*log_received=*/false);
  emulator_ = std::make_unique<MotorEmulator>(config, bus, sim);
  thread_ = std::make_unique<EmulatorThread>(*emulator_, *motor_end_);
}

DryRunBus::~DryRunBus() {
  thread_.reset();
}

}  // namespace hw
