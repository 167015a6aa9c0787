#include "hw/can_limb.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <csignal>
#include <cstring>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include "hw/require.h"
#include "sim2d/kinematics.h"

namespace hw {
namespace {

using internal::Require;

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kMsPerS = 1000.0;
constexpr uint32_t kMaxMotorId = 255;  // the reply carries the id in one byte
constexpr uint32_t kMaxStandardId = 0x7FF;
constexpr double kMinGearRatio = 0.01;
constexpr double kMaxGearRatio = 1000.0;
constexpr double kMaxZeroOffset = 2.0 * std::numbers::pi;
constexpr double kMaxLimitDeg = 180.0;

std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the stop flag is written from a signal handler");

extern "C" void OnStopSignal(int signal) {
  g_stop_signal.store(signal, std::memory_order_relaxed);
  g_stop_requested.store(true, std::memory_order_release);
}

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

std::string Fixed(double value, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Config

void JointCanConfig::Validate(const std::string& prefix) const {
  const std::string p = prefix + ".";
  Require(can_id >= 1 && can_id <= kMaxMotorId, p + "can_id", can_id, "[1, 255]");
  Require(direction == 1 || direction == -1, p + "direction", direction, "+1 or -1");
  Require(gear_ratio >= kMinGearRatio && gear_ratio <= kMaxGearRatio, p + "gear_ratio", gear_ratio,
          "[0.01, 1000]");
  Require(std::abs(zero_offset_rad) <= kMaxZeroOffset, p + "zero_offset_rad", zero_offset_rad,
          "[-2π, 2π] rad");
  Require(soft_lower_deg >= -kMaxLimitDeg && soft_lower_deg <= kMaxLimitDeg, p + "soft_lower_deg",
          soft_lower_deg, "[-180, 180] deg");
  Require(soft_upper_deg >= -kMaxLimitDeg && soft_upper_deg <= kMaxLimitDeg, p + "soft_upper_deg",
          soft_upper_deg, "[-180, 180] deg");
  Require(soft_lower_deg < soft_upper_deg, p + "soft_lower_deg", soft_lower_deg,
          "below " + p + "soft_upper_deg");
  motor.Validate(p + "motor");
}

std::array<JointCanConfig, sim2d::kNumJoints> DefaultJointCanConfigs() {
  // 5° inside LimbConfig's default joint limits (-90..120, -165..5, -120..120).
  constexpr double kLower[] = {-85.0, -160.0, -115.0};
  constexpr double kUpper[] = {115.0, 0.0, 115.0};
  std::array<JointCanConfig, sim2d::kNumJoints> joints;
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    joints[i].can_id = static_cast<uint32_t>(i + 1);
    joints[i].soft_lower_deg = kLower[i];
    joints[i].soft_upper_deg = kUpper[i];
  }
  return joints;
}

double JointAngleFromMotor(const JointCanConfig& j, double p_motor_rad) {
  return j.direction * p_motor_rad / j.gear_ratio + j.zero_offset_rad;
}

double MotorPositionFromJoint(const JointCanConfig& j, double q_rad) {
  return j.direction * j.gear_ratio * (q_rad - j.zero_offset_rad);
}

MitCommand MotorCommandFromJoint(const JointCanConfig& j, const sim2d::ImpedanceCommand& c) {
  const double g2 = j.gear_ratio * j.gear_ratio;
  MitCommand m;
  m.p_rad = MotorPositionFromJoint(j, c.p_ref_rad);
  m.v_rad_s = j.direction * j.gear_ratio * c.omega_ref_rad_s;
  m.kp = c.kp_nm_per_rad / g2;
  m.kd = c.kd_nm_s_per_rad / g2;
  m.tau_ff_nm = j.direction * c.tau_ff_nm / j.gear_ratio;
  return m;
}

sim2d::ImpedanceCommand JointCommandFromMotor(const JointCanConfig& j, const MitCommand& m) {
  const double g2 = j.gear_ratio * j.gear_ratio;
  sim2d::ImpedanceCommand c;
  c.p_ref_rad = JointAngleFromMotor(j, m.p_rad);
  c.omega_ref_rad_s = j.direction * m.v_rad_s / j.gear_ratio;
  c.kp_nm_per_rad = m.kp * g2;
  c.kd_nm_s_per_rad = m.kd * g2;
  c.tau_ff_nm = j.direction * j.gear_ratio * m.tau_ff_nm;
  return c;
}

void CanLimbConfig::Validate() const {
  std::set<uint32_t> ids;
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    const std::string prefix = "real.joints[" + std::to_string(i) + "]";
    const JointCanConfig& j = joints[i];
    j.Validate(prefix);
    // The motor reports positions only within its range: past it the reading saturates, and the
    // soft limits could no longer be watched.
    for (const auto& [name, deg] : {std::pair{".soft_lower_deg", j.soft_lower_deg},
                                    std::pair{".soft_upper_deg", j.soft_upper_deg}}) {
      const double p = MotorPositionFromJoint(j, deg * kRadPerDeg);
      Require(p >= j.motor.p_min_rad && p <= j.motor.p_max_rad, prefix + name, deg,
              "a joint angle whose motor position (" + Fixed(p, 3) +
                  " rad with this gear ratio and zero offset) is inside the motor's position "
                  "range [" +
                  Fixed(j.motor.p_min_rad, 3) + ", " + Fixed(j.motor.p_max_rad, 3) + "] rad");
    }
    Require(ids.insert(j.can_id).second, prefix + ".can_id", j.can_id, "unique among the joints");
    Require(j.can_id != master_can_id, prefix + ".can_id", j.can_id,
            "different from real.master_can_id");
    const double g2 = j.gear_ratio * j.gear_ratio;
    const std::string n = "[" + std::to_string(i) + "]";
    Require(kp_nm_per_rad[i] >= 0 && kp_nm_per_rad[i] <= j.motor.kp_max * g2,
            "real.kp_nm_per_rad" + n, kp_nm_per_rad[i],
            "[0, " + std::to_string(j.motor.kp_max * g2) + "] N·m/rad (the motor's kp range)");
    Require(kd_nm_s_per_rad[i] > 0 && kd_nm_s_per_rad[i] <= j.motor.kd_max * g2,
            "real.kd_nm_s_per_rad" + n, kd_nm_s_per_rad[i],
            "(0, " + std::to_string(j.motor.kd_max * g2) + "] N·m·s/rad (the motor's kd range)");
  }
  Require(master_can_id <= kMaxStandardId, "real.master_can_id", master_can_id, "[0, 0x7FF]");
  Require(control_period_s >= 0.001 && control_period_s <= 0.1, "real.control_period_s",
          control_period_s, "[0.001, 0.1] s");
  Require(velocity_limit_rad_s > 0 && velocity_limit_rad_s <= 100, "real.velocity_limit_rad_s",
          velocity_limit_rad_s, "(0, 100] rad/s");
  Require(windup_limit_factor >= 1 && windup_limit_factor <= 100, "real.windup_limit_factor",
          windup_limit_factor, "[1, 100]");
  limb.Validate();
  load.Validate();
  Require(gravity_m_s2 >= 0 && gravity_m_s2 <= 50, "real.gravity_m_s2", gravity_m_s2,
          "[0, 50] m/s²");
  Require(stale_periods >= 1 && stale_periods <= 100, "real.stale_periods", stale_periods,
          "[1, 100]");
  Require(startup_timeout_s > 0 && startup_timeout_s <= 10, "real.startup_timeout_s",
          startup_timeout_s, "(0, 10] s");
  Require(homing_speed_rad_s > 0 && homing_speed_rad_s <= velocity_limit_rad_s,
          "real.homing_speed_rad_s", homing_speed_rad_s,
          "(0, real.velocity_limit_rad_s = " + std::to_string(velocity_limit_rad_s) + "] rad/s");
  Require(homing_gain_1_s > 0 && homing_gain_1_s <= 100, "real.homing_gain_1_s", homing_gain_1_s,
          "(0, 100] 1/s");
  Require(homing_tolerance_deg > 0 && homing_tolerance_deg <= 10, "real.homing_tolerance_deg",
          homing_tolerance_deg, "(0, 10] deg");
  Require(homing_timeout_s > 0 && homing_timeout_s <= 600, "real.homing_timeout_s",
          homing_timeout_s, "(0, 600] s");
  Require(stop_hold_s >= 0 && stop_hold_s <= 1, "real.stop_hold_s", stop_hold_s, "[0, 1] s");
  Require(reply_jump_margin_rad >= 0 && reply_jump_margin_rad <= 10, "real.reply_jump_margin_rad",
          reply_jump_margin_rad, "[0, 10] rad");
}

const char* ToString(StopCause cause) {
  switch (cause) {
    case StopCause::kStopRequest:
      return "stop request";
    case StopCause::kStaleFeedback:
      return "stale feedback";
    case StopCause::kErrorFrame:
      return "error frame";
    case StopCause::kBusOff:
      return "bus-off";
    case StopCause::kWriteFailed:
      return "write failed";
    case StopCause::kSilentMotor:
      return "silent motor";
    case StopCause::kOutOfLimits:
      return "out of soft limits";
    case StopCause::kMotorFault:
      return "motor fault";
    case StopCause::kHomingTimeout:
      return "homing timeout";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// Stop signals

std::atomic<bool>& StopRequested() {
  return g_stop_requested;
}

void InstallStopSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  // No SA_RESTART: a blocking wait returns EINTR and the loop sees the flag at once.
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int StopSignal() {
  return g_stop_signal.load(std::memory_order_relaxed);
}

void ClearStopRequest() {
  g_stop_signal.store(0);
  g_stop_requested.store(false);
}

std::string RequestRealtimeScheduling(int priority, bool lock_memory) {
  const int lo = sched_get_priority_min(SCHED_FIFO);
  const int hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    return "SCHED_FIFO priority " + std::to_string(priority) + " is outside [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  sched_param param{};
  param.sched_priority = priority;
  if (const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); err != 0) {
    return std::string("pthread_setschedparam(SCHED_FIFO): ") + std::strerror(err);
  }
  // Page faults in the loop cost milliseconds: keep the process resident.
  if (lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    return std::string("SCHED_FIFO set, but mlockall failed: ") + std::strerror(errno);
  }
  return "";
}

Percentiles ComputePercentiles(std::vector<double> samples) {
  Percentiles out;
  out.count = samples.size();
  if (samples.empty()) return out;
  std::sort(samples.begin(), samples.end());
  // Nearest rank: the smallest sample with at least p % of the samples at or below it.
  auto rank = [&](double p) {
    const size_t n = samples.size();
    const size_t k = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(n)));
    return samples[std::clamp<size_t>(k, 1, n) - 1];
  };
  out.p50 = rank(50);
  out.p95 = rank(95);
  out.p99 = rank(99);
  out.max = samples.back();
  return out;
}

// ---------------------------------------------------------------------------------------------
// CanLimb

CanLimb::CanLimb(const CanLimbConfig& config, CanBus& bus, const std::atomic<bool>* stop_flag)
    : config_((config.Validate(), config)),
      bus_(bus),
      stop_flag_(stop_flag),
      dynamics_(config.limb, config.load, config.gravity_m_s2),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(config.control_period_s))) {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    lower_rad_[j] = config_.joints[j].soft_lower_deg * kRadPerDeg;
    upper_rad_[j] = config_.joints[j].soft_upper_deg * kRadPerDeg;
  }
  // A run of a few minutes at 100 Hz without reallocating in the loop.
  constexpr size_t kReservedSamples = 1 << 16;
  jitter_samples_s_.reserve(kReservedSamples);
  latency_samples_s_.reserve(kReservedSamples * sim2d::kNumJoints);
}

CanLimb::~CanLimb() {
  Shutdown();
}

void CanLimb::Shutdown() {
  if (!in_motor_mode_) return;
  try {
    SendZeroVelocityAndExit();
  } catch (...) {
    // A destructor must not throw; the motors time out on their own (25 ms limp in the firmware).
  }
}

std::string CanLimb::JointName(int joint) const {
  return "joint J" + std::to_string(joint + 1) + " (CAN id " +
         std::to_string(config_.joints[joint].can_id) + ")";
}

void CanLimb::Stop(StopCause cause, int joint, const std::string& detail) {
  std::string message = std::string("limb stopped (") + ToString(cause) + ")";
  if (joint >= 0) message += ": " + JointName(joint);
  message += ": " + detail + " [bus " + bus_.name() + "]";
  if (in_motor_mode_) {
    message += SendZeroVelocityAndExit()
                   ? "; sent zero velocity and exit motor mode"
                   : "; tried to send zero velocity and exit motor mode, but the bus refused (" +
                         bus_.last_error() + ")";
  }
  started_ = false;
  stopped_.emplace(cause, joint, message);
  throw *stopped_;
}

CanFrame CanLimb::SpecialFrame(int joint, MitSpecial special) const {
  const auto bytes = SpecialFrameBytes(special);
  CanFrame frame;
  frame.id = config_.joints[joint].can_id;
  frame.len = kMitCommandLen;
  std::copy(bytes.begin(), bytes.end(), frame.data.begin());
  return frame;
}

bool CanLimb::SendSpecialToAll(MitSpecial special) {
  std::array<CanFrame, sim2d::kNumJoints> frames;
  for (int j = 0; j < sim2d::kNumJoints; ++j) frames[j] = SpecialFrame(j, special);
  return bus_.SendBatch(frames);
}

bool CanLimb::SendZeroVelocityAndExit() {
  // Zero velocity under the normal law (damping, feed-forward) holds the limb briefly; then motor
  // mode is left and the motors go limp. Frames received meanwhile are drained, not acted on: the
  // limb is already stopping.
  std::array<CanFrame, sim2d::kNumJoints> frames;
  sim2d::JointVector q, omega;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    q[j] = feedback_[j].q_rad;
    omega[j] = feedback_[j].omega_rad_s;
  }
  const sim2d::JointVector bias = config_.bias_feedforward && q.allFinite() && omega.allFinite()
                                      ? dynamics_.BiasTorques(q, omega)
                                      : sim2d::JointVector::Zero();
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const JointCanConfig& joint = config_.joints[j];
    const sim2d::ImpedanceCommand hold{q[j], 0.0, 0.0, config_.kd_nm_s_per_rad[j], bias[j]};
    last_sent_[j] = MotorCommandFromJoint(joint, hold);
    const auto bytes = PackCommand(last_sent_[j], joint.motor);
    frames[j] = CanFrame{};
    frames[j].id = joint.can_id;
    frames[j].len = kMitCommandLen;
    std::copy(bytes.begin(), bytes.end(), frames[j].data.begin());
  }
  safe_omega_.setZero();
  const bool zero_sent = bus_.SendBatch(frames);
  const Clock::time_point hold_end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(config_.stop_hold_s));
  for (Clock::time_point now = Clock::now(); now < hold_end; now = Clock::now()) {
    bus_.Receive(hold_end - now);
  }
  const bool exit_sent = SendSpecialToAll(MitSpecial::kExitMotorMode);
  in_motor_mode_ = false;
  return zero_sent && exit_sent;
}

void CanLimb::CheckStopFlag() {
  if (stop_flag_ == nullptr || !stop_flag_->load(std::memory_order_acquire)) return;
  const int signal = StopSignal();
  const std::string what = signal == SIGINT    ? "SIGINT received"
                           : signal == SIGTERM ? "SIGTERM received"
                                               : "stop requested";
  Stop(StopCause::kStopRequest, -1, what);
}

void CanLimb::HandleFrame(const CanFrame& frame, Clock::time_point now) {
  if (frame.error()) {
    const bool bus_off = (frame.id & kCanErrBusOff) || bus_.state() == BusState::kBusOff;
    Stop(bus_off ? StopCause::kBusOff : StopCause::kErrorFrame, -1,
         "error frame: " + DescribeErrorFrame(frame));
  }
  if (frame.remote() || frame.extended() || frame.fd || frame.can_id() != config_.master_can_id) {
    ++counters_.frames_ignored;
    return;
  }
  if (frame.len < kMitReplyLen) {
    ++counters_.replies_rejected;
    return;
  }
  int j = 0;
  while (j < sim2d::kNumJoints && config_.joints[j].can_id != frame.data[0]) ++j;
  if (j == sim2d::kNumJoints) {
    ++counters_.replies_rejected;
    return;
  }
  const JointCanConfig& joint = config_.joints[j];
  const std::optional<MitReply> reply =
      UnpackReply(std::span(frame.data.data(), frame.len), joint.motor);
  assert(reply.has_value());
  const double q = JointAngleFromMotor(joint, reply->p_rad);
  JointFeedback& fb = feedback_[j];
  if (fb.valid) {
    // No joint turns faster than its motor's speed range: a bigger jump is a corrupted frame.
    const double v_max =
        std::max(std::abs(joint.motor.v_min_rad_s), std::abs(joint.motor.v_max_rad_s)) /
        joint.gear_ratio;
    const double bound = v_max * Seconds(now - fb.time) + config_.reply_jump_margin_rad;
    if (std::abs(q - fb.q_rad) > bound) {
      ++counters_.replies_rejected;
      return;
    }
  }
  fb.valid = true;
  fb.time = now;
  fb.q_rad = q;
  fb.omega_rad_s = joint.direction * reply->v_rad_s / joint.gear_ratio;
  fb.tau_nm = joint.direction * joint.gear_ratio * reply->tau_nm;
  ++counters_.replies;
  if (reply->temperature_c) temperature_c_[j] = reply->temperature_c;
  if (awaiting_reply_[j]) {
    latency_samples_s_.push_back(Seconds(now - step_send_time_));
    awaiting_reply_[j] = false;
  }
  fresh_this_step_[j] = true;
  if (reply->error_code.value_or(0) != 0) {
    Stop(StopCause::kMotorFault, j,
         "the motor reports error code " + std::to_string(*reply->error_code));
  }
}

void CanLimb::Pump(Clock::time_point until) {
  for (;;) {
    CheckStopFlag();
    const Clock::time_point now = Clock::now();
    if (now >= until) return;
    const std::optional<CanFrame> frame = bus_.Receive(until - now);
    if (bus_.state() == BusState::kBusOff)
      Stop(StopCause::kBusOff, -1, "the controller is bus-off");
    if (frame) HandleFrame(*frame, Clock::now());
  }
}

void CanLimb::CheckStale() {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (fresh_this_step_[j]) {
      missed_in_a_row_[j] = 0;
      continue;
    }
    ++counters_.replies_missed;
    if (++missed_in_a_row_[j] < config_.stale_periods) continue;
    const double age_ms = feedback_[j].valid ? Seconds(Clock::now() - feedback_[j].time) * kMsPerS
                                             : std::numeric_limits<double>::infinity();
    Stop(StopCause::kStaleFeedback, j,
         "no reply to the last " + std::to_string(missed_in_a_row_[j]) + " commands (feedback " +
             Fixed(age_ms, 1) + " ms old, limit " + std::to_string(config_.stale_periods) +
             " control periods of " + Fixed(config_.control_period_s * kMsPerS, 1) + " ms)");
  }
}

sim2d::JointVector CanLimb::SafeOmega(const sim2d::JointVector& omega_cmd) {
  const double dt = config_.control_period_s;
  sim2d::JointVector w;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    double v = omega_cmd[j];
    if (!std::isfinite(v)) {
      ++counters_.nonfinite_commands;
      v = 0.0;
    }
    v = std::clamp(v, -config_.velocity_limit_rad_s, config_.velocity_limit_rad_s);
    // Never further into a soft limit: at most the speed that reaches it in one step, and at or
    // over it only away from it.
    const double q = feedback_[j].q_rad;
    const double v_up = std::max(0.0, (upper_rad_[j] - q) / dt);
    const double v_down = std::min(0.0, (lower_rad_[j] - q) / dt);
    if (v > v_up || v < v_down) {
      ++counters_.limit_suppressions[j];
      v = std::clamp(v, v_down, v_up);
    }
    w[j] = v;
  }
  return w;
}

void CanLimb::UpdateState() {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    state_.q_rad[j] = feedback_[j].q_rad;
    state_.omega_rad_s[j] = feedback_[j].omega_rad_s;
    state_.tau_nm[j] = feedback_[j].tau_nm;
    state_.at_limit[j] = state_.q_rad[j] <= lower_rad_[j] || state_.q_rad[j] >= upper_rad_[j];
  }
  state_.p_W_m = sim2d::ForwardKinematics(config_.limb, state_.q_rad);
  // A real limb senses no contacts; only limits and broken numbers are interference here.
  state_.contacts = sim2d::Contacts{};
  const bool finite =
      state_.q_rad.allFinite() && state_.omega_rad_s.allFinite() && state_.tau_nm.allFinite();
  if (!finite) {
    state_.interference = sim2d::Interference::kNotFinite;
  } else if (std::any_of(state_.at_limit.begin(), state_.at_limit.end(),
                         [](bool b) { return b; })) {
    state_.interference = sim2d::Interference::kJointLimit;
  } else {
    state_.interference = sim2d::Interference::kNone;
  }
}

void CanLimb::Start() {
  if (stopped_) throw *stopped_;
  if (started_) return;
  CheckStopFlag();
  feedback_ = {};
  awaiting_reply_.fill(false);
  // From here a stop must take the motors out of motor mode again.
  in_motor_mode_ = true;
  if (!SendSpecialToAll(MitSpecial::kEnterMotorMode)) {
    Stop(StopCause::kWriteFailed, -1, "enter motor mode: " + bus_.last_error());
  }
  const Clock::time_point give_up =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(config_.startup_timeout_s));
  auto all_answered = [&] {
    return std::all_of(feedback_.begin(), feedback_.end(),
                       [](const JointFeedback& fb) { return fb.valid; });
  };
  Clock::time_point resend = Clock::now() + period_;
  for (Clock::time_point now = Clock::now(); !all_answered() && now < give_up; now = Clock::now()) {
    CheckStopFlag();
    if (now >= resend) {
      // A lost frame must not fail the start: ask the silent motors again every period.
      for (int j = 0; j < sim2d::kNumJoints; ++j) {
        if (!feedback_[j].valid && !bus_.Send(SpecialFrame(j, MitSpecial::kEnterMotorMode))) {
          Stop(StopCause::kWriteFailed, -1, "enter motor mode: " + bus_.last_error());
        }
      }
      resend = now + period_;
    }
    // Waits at most until the next resend, so that a stop request is seen promptly too.
    const std::optional<CanFrame> frame = bus_.Receive(std::min(give_up, resend) - now);
    if (bus_.state() == BusState::kBusOff)
      Stop(StopCause::kBusOff, -1, "the controller is bus-off");
    if (frame) HandleFrame(*frame, Clock::now());
  }
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (!feedback_[j].valid) {
      Stop(StopCause::kSilentMotor, j,
           "no reply to 'enter motor mode' within " + Fixed(config_.startup_timeout_s, 2) +
               " s; check its power, wiring and CAN id");
    }
  }
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const double q = feedback_[j].q_rad;
    if (!(q >= lower_rad_[j] && q <= upper_rad_[j])) {
      Stop(StopCause::kOutOfLimits, j,
           "measured at " + Fixed(q * kDegPerRad, 1) + " deg, outside its soft limits [" +
               Fixed(config_.joints[j].soft_lower_deg, 1) + ", " +
               Fixed(config_.joints[j].soft_upper_deg, 1) +
               "] deg; move it inside by hand and start again");
    }
    p_ref_[j] = q;
  }
  started_ = true;
  omega_cmd_.setZero();
  missed_in_a_row_.fill(0);
  deadline_ = Clock::now();
  UpdateState();
  state_.t_s = 0.0;
}

void CanLimb::Reset(const sim2d::JointVector& q_home_rad) {
  if (stopped_) throw *stopped_;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (!(q_home_rad[j] >= lower_rad_[j] && q_home_rad[j] <= upper_rad_[j])) {
      throw std::runtime_error("CanLimb::Reset: home posture " + JointName(j) + " = " +
                               Fixed(q_home_rad[j] * kDegPerRad, 1) +
                               " deg is outside its soft limits [" +
                               Fixed(config_.joints[j].soft_lower_deg, 1) + ", " +
                               Fixed(config_.joints[j].soft_upper_deg, 1) + "] deg");
    }
  }
  Start();
  // Homing: a proportional move, capped in speed, through the normal (safe) control step.
  const double tolerance = config_.homing_tolerance_deg * kRadPerDeg;
  const Clock::time_point give_up =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(config_.homing_timeout_s));
  for (;;) {
    const sim2d::JointVector error = q_home_rad - state_.q_rad;
    int worst = 0;
    const double worst_error = error.cwiseAbs().maxCoeff(&worst);
    if (worst_error <= tolerance) break;
    if (Clock::now() > give_up) {
      Stop(StopCause::kHomingTimeout, worst,
           Fixed(worst_error * kDegPerRad, 1) + " deg from home after " +
               Fixed(config_.homing_timeout_s, 1) + " s");
    }
    const double cap = config_.homing_speed_rad_s;
    Command((config_.homing_gain_1_s * error).cwiseMax(-cap).cwiseMin(cap));
    Advance();
  }
  omega_cmd_.setZero();
  state_.t_s = 0.0;
}

void CanLimb::Command(const sim2d::JointVector& omega_cmd_rad_s) {
  omega_cmd_ = omega_cmd_rad_s;
}

void CanLimb::HoldUntil(const std::atomic<bool>& release) {
  const sim2d::JointVector command = omega_cmd_;
  const double t_s = state_.t_s;
  omega_cmd_.setZero();
  while (!release.load(std::memory_order_acquire)) Advance();
  omega_cmd_ = command;
  state_.t_s = t_s;
}

std::string CanLimb::TimingSummary() const {
  const Percentiles j = jitter_s();
  const Percentiles l = latency_s();
  constexpr double kUsPerS = 1e6;
  auto us = [&](double s) { return Fixed(s * kUsPerS, 0); };
  return "loop jitter p50/p95/p99/max " + us(j.p50) + "/" + us(j.p95) + "/" + us(j.p99) + "/" +
         us(j.max) + " us over " + std::to_string(j.count) +
         " steps; command-to-reply latency p50/p95/p99/max " + us(l.p50) + "/" + us(l.p95) + "/" +
         us(l.p99) + "/" + us(l.max) + " us over " + std::to_string(l.count) + " replies; " +
         std::to_string(counters_.replies_missed) + " replies missed, " +
         std::to_string(counters_.replies_rejected) + " rejected, " +
         std::to_string(counters_.overruns) + " overruns";
}

void CanLimb::Advance() {
  if (stopped_) throw *stopped_;
  assert(started_ && "CanLimb::Advance before Start/Reset");
  CheckStopFlag();

  // Schedule: absolute deadlines one period apart. A caller more than a period late (a pause, a
  // --step prompt) restarts the schedule.
  const Clock::time_point now = Clock::now();
  if (now - deadline_ > period_) {
    ++counters_.late_starts;
    deadline_ = now + period_;
  } else {
    deadline_ += period_;
    if (deadline_ <= now) ++counters_.overruns;
  }

  // Command: the safety layer, then SimLimb's velocity law per joint, in motor terms.
  const double dt = config_.control_period_s;
  safe_omega_ = SafeOmega(omega_cmd_);
  const sim2d::JointVector bias = config_.bias_feedforward
                                      ? dynamics_.BiasTorques(state_.q_rad, state_.omega_rad_s)
                                      : sim2d::JointVector::Zero();
  std::array<CanFrame, sim2d::kNumJoints> frames;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const JointCanConfig& joint = config_.joints[j];
    const double kp = config_.kp_nm_per_rad[j];
    const double q = feedback_[j].q_rad;
    // sim2d::VelocityServoStep's rule with the soft limits woven in, so it is not called here: the
    // integrated reference is clamped to the soft limits before the windup band (a joint pushed
    // past a limit by more than the band gets a reference within the band, not at the limit), and
    // with kp = 0 the reference follows the joint only as far as the soft limits.
    p_ref_[j] = std::clamp(p_ref_[j] + dt * safe_omega_[j], lower_rad_[j], upper_rad_[j]);
    if (kp > 0) {
      const double torque_limit = joint.gear_ratio * std::max(std::abs(joint.motor.t_min_nm),
                                                              std::abs(joint.motor.t_max_nm));
      const double windup = config_.windup_limit_factor * torque_limit / kp;
      p_ref_[j] = std::clamp(p_ref_[j], q - windup, q + windup);
    } else {
      // Pure velocity mode: the position term is off, so the reference just follows the joint.
      p_ref_[j] = std::clamp(q, lower_rad_[j], upper_rad_[j]);
    }
    const sim2d::ImpedanceCommand law{p_ref_[j], safe_omega_[j], kp, config_.kd_nm_s_per_rad[j],
                                      bias[j]};
    last_sent_[j] = MotorCommandFromJoint(joint, law);
    bool nudged = false;
    const auto bytes = PackCommand(last_sent_[j], joint.motor, &nudged);
    if (nudged) ++counters_.nudged_commands;
    frames[j] = CanFrame{};
    frames[j].id = joint.can_id;
    frames[j].len = kMitCommandLen;
    std::copy(bytes.begin(), bytes.end(), frames[j].data.begin());
  }
  step_send_time_ = Clock::now();
  if (!bus_.SendBatch(frames)) Stop(StopCause::kWriteFailed, -1, bus_.last_error());
  awaiting_reply_.fill(true);
  fresh_this_step_.fill(false);

  // Wait for the deadline, collecting replies; then the step's feedback is judged.
  Pump(deadline_);
  jitter_samples_s_.push_back(Seconds(Clock::now() - deadline_));
  ++counters_.steps;
  CheckStale();
  UpdateState();
  state_.t_s += dt;
}

}  // namespace hw
