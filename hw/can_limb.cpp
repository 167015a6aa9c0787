#include "hw/can_limb.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "base/demand.h"
#include "hw/emergency_stop.h"
#include "sim2d/kinematics.h"

namespace hw {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kMsPerS = 1000.0;

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// A reply is taken to answer the oldest frame its motor left unanswered, unless its latency from
// that frame differs from the last reply's by more than this fraction of the gap to the next
// frame, and a later frame (already sent when it came) explains it within this fraction of the gap
// to the frame before: then the frames before that one were lost. A delay that creeps up, by less
// than this fraction of a gap per frame or by more, matches none of the later frames.
constexpr double kLostFrameTolerance = 0.25;

// What a stale-feedback stop asks to check.
constexpr const char* kStaleAdvice =
    "; check the motor's power and wiring, the link (cannelloni's -t), a peer on the same machine "
    "(an emulator starved of the CPU logs its lag), and real.stale_periods";

}  // namespace

const char* ToString(StopCause cause) {
  static constexpr std::array<const char*, kNumStopCauses> kNames{
      "stop request",    "stale feedback",     "error frame",   "bus-off",        "write failed",
      "silent motor",    "out of soft limits", "motor fault",   "homing timeout", "temperature",
      "past soft limit", "drive watchdog",     "encoder drift", "heartbeat lost"};
  return kNames[static_cast<std::size_t>(cause)];
}

const char* ToString(LimbLifecycle lifecycle) {
  static constexpr std::array<const char*, 5> kNames{"unconfigured", "enabled", "running",
                                                     "stopping", "stopped"};
  return kNames[static_cast<std::size_t>(lifecycle)];
}

// ---------------------------------------------------------------------------------------------
// CanLimb

namespace {

const CanLimbConfig& Checked(const CanLimbConfig& config, const LimbModel& model) {
  base::Check(config, "real");
  base::Check(model.limb, "limb");
  base::Check(model.load, "load");
  base::Check(model.motor, "motor");
  base::CheckRule([&] { CheckRealFitsMotor(config, model.motor); },
                  base::KeyMap().Add("real", config).Add("motor", model.motor));
  if (!(model.control_period_s >= kMinControlPeriod_s &&
        model.control_period_s <= kMaxControlPeriod_s)) {
    throw std::invalid_argument("control period " +
                                base::FormatFixed(model.control_period_s * kMsPerS, 3) +
                                " ms: a real limb runs at [1, 100] ms");
  }
  if (!(config.poll_lead_s < model.control_period_s)) {
    throw std::invalid_argument(
        "real.poll_lead_s = " + base::FormatFixed(config.poll_lead_s * kMsPerS, 3) +
        " ms: expected below the control period of " +
        base::FormatFixed(model.control_period_s * kMsPerS, 3) + " ms");
  }
  if (!(config.drive_watchdog_s > model.control_period_s)) {
    throw std::invalid_argument(
        "real.drive_watchdog_s = " + base::FormatFixed(config.drive_watchdog_s * kMsPerS, 3) +
        " ms: expected over the control period of " +
        base::FormatFixed(model.control_period_s * kMsPerS, 3) +
        " ms (the motors would go limp between two steps)");
  }
  if (!(model.gravity_m_s2 >= 0 && model.gravity_m_s2 <= 50)) {
    throw std::invalid_argument("gravity " + base::FormatFixed(model.gravity_m_s2, 3) +
                                " m/s²: expected [0, 50]");
  }
  return config;
}

}  // namespace

CanLimb::CanLimb(const CanLimbConfig& config, const LimbModel& model, CanBus& bus,
                 const std::atomic<bool>* stop_flag, std::unique_ptr<const MotorProtocol> protocol)
    : config_(Checked(config, model)),
      model_(model),
      bus_(bus),
      stop_flag_(stop_flag),
      protocol_(protocol ? std::move(protocol) : MakeMotorProtocol(config.bus, model.motor)),
      dynamics_(model.limb, model.load, model.gravity_m_s2),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(model.control_period_s))),
      controller_(model.motor, model.control_period_s) {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    lower_rad_[j] = config_.soft_lower_deg[j] * kRadPerDeg;
    upper_rad_[j] = config_.soft_upper_deg[j] * kRadPerDeg;
  }
}

CanLimb::~CanLimb() {
  Shutdown();
  // Whatever happened in Shutdown, no stop of this limb may stay armed: its bus's descriptor is
  // closed after this.
  DisarmEmergencyStop(this);
}

bool CanLimb::in_motor_mode() const {
  return lifecycle_ == LimbLifecycle::kEnabled || lifecycle_ == LimbLifecycle::kRunning ||
         lifecycle_ == LimbLifecycle::kStopping;
}

void CanLimb::Shutdown() {
  if (!in_motor_mode()) return;
  try {
    SendZeroVelocityAndExit();
  } catch (...) {
    // A destructor must not throw; the motors time out on their own (25 ms limp in the firmware).
  }
}

std::string CanLimb::JointName(int joint) const {
  return "joint J" + std::to_string(joint + 1) + " (CAN id " +
         std::to_string(config_.bus.can_id[joint]) + ")";
}

void CanLimb::Stop(StopCause cause, int joint, const std::string& detail) {
  std::string message = std::string("limb stopped (") + ToString(cause) + ")";
  if (joint >= 0) message += ": " + JointName(joint);
  message += ": " + detail + " [bus " + bus_.name() + "]";
  if (in_motor_mode()) {
    // Motors gone limp for want of commands are not commanded again: a limb that dropped meanwhile
    // must not be jerked back by a hold computed from readings taken before the drop.
    const bool hold = cause != StopCause::kDriveWatchdog;
    const char* what = hold ? "zero velocity and exit motor mode" : "exit motor mode only";
    message += SendZeroVelocityAndExit(hold)
                   ? std::string("; sent ") + what
                   : std::string("; tried to send ") + what + ", but the bus refused (" +
                         bus_.last_error() + ")";
  }
  lifecycle_ = LimbLifecycle::kStopped;
  stopped_.emplace(cause, joint, message);
  throw *stopped_;
}

std::vector<CanFrame> CanLimb::DisableFrames() const {
  std::vector<CanFrame> frames;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const std::vector<CanFrame> joint = protocol_->DisableFrames(j);
    frames.insert(frames.end(), joint.begin(), joint.end());
  }
  return frames;
}

std::array<CanFrame, sim2d::kNumJoints> CanLimb::ZeroVelocityFrames(
    const sim2d::JointVector& q, const sim2d::JointVector& bias,
    sim2d::ImpedanceCommands* commands) const {
  std::array<CanFrame, sim2d::kNumJoints> frames;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    // Damping alone (kp = 0: the angle in the frame does not matter) and the feed-forward.
    const sim2d::ImpedanceCommand hold{q[j], 0.0, 0.0, model_.motor.kd_nm_s_per_rad[j], bias[j]};
    if (commands != nullptr) (*commands)[j] = hold;
    frames[j] = protocol_->CommandFrame(j, hold);
  }
  return frames;
}

bool CanLimb::SendZeroVelocityAndExit(bool hold) {
  // Zero velocity under the normal law (damping, feed-forward) holds the limb briefly; then motor
  // mode is left and the motors go limp. Frames received meanwhile are drained, not acted on: the
  // limb is already stopping.
  sim2d::JointVector q, omega;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    q[j] = feedback_[j].q_rad;
    omega[j] = feedback_[j].omega_rad_s;
  }
  const sim2d::JointVector bias =
      model_.motor.bias_feedforward && q.allFinite() && omega.allFinite()
          ? dynamics_.BiasTorques(q, omega)
          : sim2d::JointVector::Zero();
  // A hold that names its angle (ODrive's position input) would pull an unmeasured joint to 0.
  if (protocol_->hold_needs_angle() &&
      !std::all_of(feedback_.begin(), feedback_.end(),
                   [](const JointFeedback& fb) { return fb.valid; })) {
    hold = false;
  }
  lifecycle_ = LimbLifecycle::kStopping;
  safe_omega_.setZero();
  const bool zero_sent = !hold || bus_.SendBatch(ZeroVelocityFrames(q, bias, &last_sent_));
  const Clock::time_point hold_end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(hold ? config_.stop_hold_s : 0.0));
  for (Clock::time_point now = Clock::now(); now < hold_end; now = Clock::now()) {
    bus_.Receive(hold_end - now);
  }
  const bool exit_sent = bus_.SendBatch(DisableFrames());
  lifecycle_ = LimbLifecycle::kStopped;
  DisarmEmergencyStop(this);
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

std::optional<int> CanLimb::HandleFrame(const CanFrame& frame, Clock::time_point now) {
  if (frame.error()) {
    const bool bus_off = (frame.id & kCanErrBusOff) || bus_.state() == BusState::kBusOff;
    Stop(bus_off ? StopCause::kBusOff : StopCause::kErrorFrame, -1,
         "error frame: " + DescribeErrorFrame(frame));
  }
  const Feedback feedback = protocol_->Decode(frame);
  switch (feedback.kind) {
    case Feedback::Kind::kIgnored:
      ++counters_.frames_ignored;
      return std::nullopt;
    case Feedback::Kind::kRejected:
      ++counters_.replies_rejected;
      return std::nullopt;
    case Feedback::Kind::kTorque:
      // Its reading's torque, sent apart (ODrive's Get_Iq).
      feedback_[feedback.joint].tau_nm = feedback.reading.tau_nm;
      return std::nullopt;
    case Feedback::Kind::kStatus:
      HandleStatus(feedback.joint, feedback.reading, now);
      return std::nullopt;
    case Feedback::Kind::kReading:
      break;
  }
  const int j = feedback.joint;
  const MotorReading& reading = feedback.reading;
  JointFeedback& fb = feedback_[j];
  if (lifecycle_ == LimbLifecycle::kEnabled && !first_reply_latency_s_[j]) {
    // Start is still matching its replies (a jumped one answers a frame too).
    ++startup_readings_[j];
    if (!first_reading_time_[j]) first_reading_time_[j] = now;
  }
  // After startup a reply answers a frame too, garbled or not.
  const bool per_frame = protocol_->feedback_mode() == FeedbackMode::kReplyPerCommand;
  const std::optional<SentFrame> answered = per_frame ? MatchReply(j, now) : std::nullopt;
  if (fb.valid) {
    // The limb turns no faster than it is commanded, plus a margin: a bigger jump is a corrupted
    // frame (the protocol's speed range, ±50 rad/s for an AK80-9, would let 0.5 rad per 10 ms by).
    const double v_max = config_.velocity_limit_rad_s + config_.reply_speed_margin_rad_s;
    const double bound = v_max * Seconds(now - fb.time) + config_.reply_jump_margin_rad;
    if (std::abs(reading.q_rad - fb.q_rad) > bound) {
      ++counters_.replies_rejected;
      return std::nullopt;
    }
  }
  if (fb.valid) CheckDrift(j, fb, reading.q_rad, reading.omega_rad_s, now);
  fb.valid = true;
  fb.time = now;
  fb.q_rad = reading.q_rad;
  fb.omega_rad_s = reading.omega_rad_s;
  if (feedback.with_torque) fb.tau_nm = reading.tau_nm;
  ++counters_.replies;
  if (answered) {
    answered_[j] = *answered;
    timing_.AddLatency(Seconds(now - answered->time));
  } else if (!per_frame && awaiting_reply_[j]) {
    timing_.AddLatency(Seconds(now - step_send_time_));
    awaiting_reply_[j] = false;
  }
  fresh_this_step_[j] = true;
  // Every fault code stops the limb: the AK driver cuts or limits its torque on each of them.
  if (reading.fault_code.value_or(0) != 0) {
    Stop(StopCause::kMotorFault, j,
         "the motor reports error code " + std::to_string(*reading.fault_code) + ": " +
             protocol_->FaultName(*reading.fault_code));
  }
  if (reading.temperature_c) CheckTemperature(j, *reading.temperature_c);
  return j;
}

void CanLimb::HandleStatus(int j, const MotorReading& status, Clock::time_point now) {
  status_time_[j] = now;
  status_seen_[j] = true;
  // The drive disarms itself on every error it reports (ODrive: the axis goes IDLE).
  if (status.fault_code.value_or(0) != 0) {
    Stop(StopCause::kMotorFault, j,
         "the drive reports error code " + std::to_string(*status.fault_code) + ": " +
             protocol_->FaultName(*status.fault_code));
  }
}

void CanLimb::CheckTemperature(int j, int temperature_c) {
  temperature_c_[j] = temperature_c;
  max_temperature_c_[j] = std::max(max_temperature_c_[j].value_or(temperature_c), temperature_c);
  const std::string reading = "the motor reports " + std::to_string(temperature_c) + " °C";
  if (temperature_c < protocol_->lowest_temperature_c()) {
    Stop(StopCause::kTemperature, j,
         reading + ", below the driver's sensor range (from " +
             std::to_string(protocol_->lowest_temperature_c()) + " °C): a sensor fault");
  }
  if (temperature_c >= config_.temperature_limit_c) {
    Stop(StopCause::kTemperature, j,
         reading + ", at or over the temperature limit of " +
             base::FormatFixed(config_.temperature_limit_c, 0) + " °C");
  }
  if (temperature_c >= config_.temperature_warn_c && !warned_hot_[j]) {
    warned_hot_[j] = true;
    ++counters_.warnings;
    if (warn_) {
      warn_(JointName(j) + ": " + reading + ", at or over the warning temperature of " +
            base::FormatFixed(config_.temperature_warn_c, 0) + " °C; the limb stops at " +
            base::FormatFixed(config_.temperature_limit_c, 0) + " °C");
    }
  }
}

void CanLimb::CheckDrift(int j, const JointFeedback& previous, double q_rad, double omega_rad_s,
                         Clock::time_point now) {
  // What the angle moved that the speed does not account for, in a window that forgets at
  // drift_window_s: a steady drift of d rad/s settles at d times it. The speed over the interval is
  // the median of the last three readings': a garbled speed that the angle's jump filter cannot
  // see counts for nothing (the angle's own garbles cancel: the next reading moves it back).
  const double dt = Seconds(now - previous.time);
  double& before = drift_omega_before_rad_s_[j];
  const double a = std::isnan(before) ? previous.omega_rad_s : before;
  const double b = previous.omega_rad_s;
  const double median = std::max(std::min(a, b), std::min(std::max(a, b), omega_rad_s));
  before = previous.omega_rad_s;
  const double unexplained = (q_rad - previous.q_rad) - median * dt;
  double& residual = drift_residual_rad_[j];
  residual = residual * std::exp(-dt / config_.drift_window_s) + unexplained;
  if (std::abs(residual) <= config_.drift_tolerance_deg * kRadPerDeg) return;
  Stop(StopCause::kEncoderDrift, j,
       "its reported angle moved " + base::FormatFixed(residual * kDegPerRad, 1) +
           " deg more than its reported speed accounts for (window " +
           base::FormatFixed(config_.drift_window_s, 2) + " s, tolerance " +
           base::FormatFixed(config_.drift_tolerance_deg, 1) +
           " deg): a drifting or slipping encoder" +
           (lifecycle_ == LimbLifecycle::kEnabled ? ", while homing" : ""));
}

void CanLimb::CheckSoftLimits(int j) {
  const double q = feedback_[j].q_rad;
  const double tolerance = config_.soft_limit_tolerance_deg * kRadPerDeg;
  const bool over = q > upper_rad_[j] + tolerance;
  const bool under = q < lower_rad_[j] - tolerance;
  if (!over && !under) return;
  const double limit_deg = over ? config_.soft_upper_deg[j] : config_.soft_lower_deg[j];
  Stop(StopCause::kSoftLimit, j,
       "measured at " + base::FormatFixed(q * kDegPerRad, 1) + " deg, past its soft " +
           (over ? "upper" : "lower") + " limit of " + base::FormatFixed(limit_deg, 1) +
           " deg by more than " + base::FormatFixed(config_.soft_limit_tolerance_deg, 1) + " deg" +
           (lifecycle_ == LimbLifecycle::kEnabled ? " while homing" : ""));
}

void CanLimb::Pump(Clock::time_point until) {
  for (;;) {
    CheckStopFlag();
    const Clock::time_point now = Clock::now();
    if (now >= until) return;
    const std::optional<CanFrame> frame = bus_.Receive(until - now);
    if (bus_.state() == BusState::kBusOff)
      Stop(StopCause::kBusOff, -1, "the controller is bus-off");
    // At startup Start itself judges the first angles (kOutOfLimits, with no tolerance); from
    // then on every reading is.
    if (frame) {
      if (const std::optional<int> joint = HandleFrame(*frame, Clock::now())) {
        CheckSoftLimits(*joint);
      }
    }
  }
}

std::optional<CanLimb::SentFrame> CanLimb::MatchReply(int j, Clock::time_point now) {
  // A motor's replies come back in order, but with no sequence number: a frame lost on the way (or
  // its reply unreadable) would make every later reply look one frame older than it is.
  std::deque<SentFrame>& frames = unanswered_[j];
  const double last_latency_s = matched_latency_s_[j];
  auto off_s = [&](std::size_t i) {
    return std::abs(Seconds(now - frames[i].time) - last_latency_s);
  };
  auto gap_s = [&](std::size_t i) { return Seconds(frames[i].time - frames[i - 1].time); };
  if (frames.empty()) {
    // More replies than frames unanswered: a frame taken for lost was answered after all, so this
    // reply answers the last one matched.
    matched_latency_s_[j] = Seconds(now - answered_[j].time);
    return std::nullopt;
  }
  std::size_t answered = 0;
  if (frames.size() >= 2 && frames[1].time <= now && off_s(0) > kLostFrameTolerance * gap_s(1)) {
    for (std::size_t i = 1; i < frames.size() && frames[i].time <= now; ++i) {
      if (off_s(i) <= kLostFrameTolerance * gap_s(i)) {
        answered = i;
        break;
      }
    }
  }
  const SentFrame match = frames[answered];
  frames.erase(frames.begin(), frames.begin() + static_cast<std::ptrdiff_t>(answered) + 1);
  matched_latency_s_[j] = Seconds(now - match.time);
  return match;
}

void CanLimb::CheckStale() {
  const bool per_frame = protocol_->feedback_mode() == FeedbackMode::kReplyPerCommand;
  const int64_t step = static_cast<int64_t>(counters_.steps) - 1;  // the one just judged
  const Clock::time_point now = Clock::now();
  // A cyclic drive answers no command: it is stale when its newest reading is stale_periods of its
  // own reading period (or of the control period, if longer) old.
  const double period_s = std::max(model_.control_period_s, protocol_->reading_period_s());
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    // A reply per command: how many steps old the command is that the newest reading answers (a
    // delay that creeps up keeps replies coming, to ever older commands).
    missed_in_a_row_[j] = fresh_this_step_[j] ? 0 : missed_in_a_row_[j] + 1;
    const double age_s = feedback_[j].valid ? Seconds(now - feedback_[j].time)
                                            : std::numeric_limits<double>::infinity();
    if (!per_frame) {
      if (!fresh_this_step_[j]) ++counters_.replies_missed;
      if (age_s <= config_.stale_periods * period_s) continue;
      Stop(StopCause::kStaleFeedback, j,
           "no reading for " + base::FormatFixed(age_s * kMsPerS, 1) + " ms (limit " +
               std::to_string(config_.stale_periods) + " periods of " +
               base::FormatFixed(period_s * kMsPerS, 1) + " ms)" + kStaleAdvice);
    }
    const int64_t behind = step - answered_[j].step;
    if (behind == 0) continue;
    ++counters_.replies_missed;
    if (behind < config_.stale_periods) continue;
    Stop(StopCause::kStaleFeedback, j,
         "no reply to the last " + std::to_string(behind) +
             " commands (its newest reading answers a command sent " +
             base::FormatFixed(Seconds(now - answered_[j].time) * kMsPerS, 1) +
             " ms ago, its last reply came " + base::FormatFixed(age_s * kMsPerS, 1) +
             " ms ago; limit " + std::to_string(config_.stale_periods) + " control periods of " +
             base::FormatFixed(model_.control_period_s * kMsPerS, 1) + " ms)" + kStaleAdvice);
  }
  const double status_period_s = protocol_->status_period_s();
  if (status_period_s <= 0) return;
  const double status_limit_s = config_.stale_periods * status_period_s;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const double age_s = Seconds(now - status_time_[j]);
    if (age_s <= status_limit_s) continue;
    Stop(StopCause::kHeartbeatLost, j,
         std::string(status_seen_[j] ? "its last heartbeat came "
                                     : "no heartbeat since enabling, ") +
             base::FormatFixed(age_s * kMsPerS, 1) + " ms ago (limit " +
             std::to_string(config_.stale_periods) + " heartbeats of " +
             base::FormatFixed(status_period_s * kMsPerS, 1) +
             " ms): the drive is off the bus or hung; check its power and heartbeat_rate_ms");
  }
}

sim2d::JointVector CanLimb::SafeOmega(const sim2d::JointVector& omega_cmd) {
  const double dt = model_.control_period_s;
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
  state_.p_W_m = sim2d::ForwardKinematics(model_.limb, state_.q_rad);
  // The replies are all the real limb knows: the policy's state and the metrics both read them.
  state_.MeasureExactly();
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
  if (lifecycle_ != LimbLifecycle::kUnconfigured) return;
  CheckStopFlag();
  feedback_ = {};
  awaiting_reply_.fill(false);
  last_command_sent_ = {};
  first_reply_latency_s_ = {};
  enables_sent_ = {};
  startup_readings_ = {};
  first_reading_time_ = {};
  drift_residual_rad_ = {};
  drift_omega_before_rad_s_.fill(std::numeric_limits<double>::quiet_NaN());
  status_time_.fill(Clock::now());
  status_seen_.fill(false);
  // From here a stop must take the motors out of motor mode again, even a crash's: zero velocity
  // (kp = 0, so the angle in the frames does not matter) held as an orderly stop would, then exit.
  // A protocol whose hold names an angle (ODrive) gets the disable frames alone: a crash knows no
  // angle to hold at.
  lifecycle_ = LimbLifecycle::kEnabled;
  if (protocol_->hold_needs_angle()) {
    ArmEmergencyStop(this, {}, 0.0, bus_.PrepareRawWrites(DisableFrames()));
  } else {
    ArmEmergencyStop(this,
                     bus_.PrepareRawWrites(ZeroVelocityFrames(sim2d::JointVector::Zero(),
                                                              sim2d::JointVector::Zero())),
                     config_.stop_hold_s, bus_.PrepareRawWrites(DisableFrames()));
  }
  std::vector<CanFrame> enable;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const std::vector<CanFrame> joint = protocol_->EnableFrames(j);
    enable.insert(enable.end(), joint.begin(), joint.end());
  }
  for (auto& sent : enables_sent_) sent.push_back(Clock::now());
  if (!bus_.SendBatch(enable)) {
    Stop(StopCause::kWriteFailed, -1, "enter motor mode: " + bus_.last_error());
  }
  // A drive with cyclic feedback may come up later than one that answers each frame (powered up
  // late, booting): it has a wait of its own.
  const bool per_frame = protocol_->feedback_mode() == FeedbackMode::kReplyPerCommand;
  const double wait_s = per_frame ? config_.startup_timeout_s : config_.cyclic_start_timeout_s;
  const Clock::time_point give_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(wait_s));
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
        if (feedback_[j].valid) continue;
        enables_sent_[j].push_back(Clock::now());
        if (!bus_.SendBatch(protocol_->EnableFrames(j))) {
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
    if (!feedback_[j].valid && per_frame) {
      Stop(StopCause::kSilentMotor, j,
           "no reply to 'enter motor mode' within " + base::FormatFixed(wait_s, 2) +
               " s (real.startup_timeout_s); check its power, wiring and CAN id");
    }
    if (!feedback_[j].valid) {
      Stop(StopCause::kSilentMotor, j,
           std::string("no state from its ") + protocol_->name() + " drive within " +
               base::FormatFixed(wait_s, 2) +
               " s of 'enter motor mode' (real.cyclic_start_timeout_s): a drive with cyclic "
               "feedback reports on its own once enabled; check its power (a drive that boots "
               "slowly needs a longer wait), wiring, CAN id and cyclic message rate");
    }
  }
  // Nothing else is in flight: a motor that replies per frame answers every 'enter motor mode' it
  // got, in order. Its replies are counted until each was answered or none came for the stale
  // limit (each reading answers one frame, so this ends); the enables left unanswered were the
  // first ones (sent before the motor listened), so its first reply answers the first enable after
  // those. A link that delays every reply past the stale limit delays them all so: the readings
  // would be that old throughout, yet each step would find some reply (to an older frame) in it. A
  // cyclic drive's readings begin with the enable it heard, which for one powered up late is not
  // the first: the first reading is timed from the last enable before it (so a cyclic link's delay
  // shows here only up to a control period).
  const double stale_limit_s = config_.stale_periods * model_.control_period_s;
  const Clock::duration quiet = std::max(
      2 * period_,
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(stale_limit_s)));
  auto unanswered = [&] {
    for (int j = 0; j < sim2d::kNumJoints; ++j) {
      if (startup_readings_[j] < static_cast<int>(enables_sent_[j].size())) return true;
    }
    return false;
  };
  for (Clock::time_point last = Clock::now(), now = last;
       per_frame && unanswered() && now - last < quiet; now = Clock::now()) {
    CheckStopFlag();
    const std::optional<CanFrame> frame = bus_.Receive(last + quiet - now);
    if (bus_.state() == BusState::kBusOff)
      Stop(StopCause::kBusOff, -1, "the controller is bus-off");
    if (frame && HandleFrame(*frame, Clock::now())) last = Clock::now();
  }
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const int lost =
        per_frame ? std::max(0, static_cast<int>(enables_sent_[j].size()) - startup_readings_[j])
                  : 0;
    int answered = std::min(lost, static_cast<int>(enables_sent_[j].size()) - 1);
    if (!per_frame) {
      while (answered + 1 < static_cast<int>(enables_sent_[j].size()) &&
             enables_sent_[j][answered + 1] <= *first_reading_time_[j]) {
        ++answered;
      }
    }
    first_reply_latency_s_[j] = Seconds(*first_reading_time_[j] - enables_sent_[j][answered]);
  }
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const double latency_s = first_reply_latency_s_[j].value_or(0.0);
    if (latency_s > stale_limit_s) {
      Stop(StopCause::kStaleFeedback, j,
           "its first reply came " + base::FormatFixed(latency_s * kMsPerS, 1) +
               " ms after 'enter motor mode', over the limit of " +
               std::to_string(config_.stale_periods) + " control periods of " +
               base::FormatFixed(model_.control_period_s * kMsPerS, 1) +
               " ms: every reply would be that old" + kStaleAdvice);
    }
  }
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    const double q = feedback_[j].q_rad;
    // Past the joint's mechanical range no hand can have put it: the reading is not the posture.
    const double tolerance = config_.soft_limit_tolerance_deg;
    const double stop_lo = model_.limb.joint_lower_deg[j], stop_hi = model_.limb.joint_upper_deg[j];
    if (!(q * kDegPerRad >= stop_lo - tolerance && q * kDegPerRad <= stop_hi + tolerance)) {
      Stop(StopCause::kOutOfLimits, j,
           "its first reading, " + base::FormatFixed(q * kDegPerRad, 1) +
               " deg, lies beyond the joint's mechanical range [" + base::FormatFixed(stop_lo, 1) +
               ", " + base::FormatFixed(stop_hi, 1) +
               "] deg (limb.joint_*_deg), where no posture is: a garbled reply, a wrong encoder "
               "zero or another motor on this CAN id; check the wiring, the CAN ids and the "
               "motor's zero, then start again (nothing moved)");
    }
    if (!(q >= lower_rad_[j] && q <= upper_rad_[j])) {
      Stop(StopCause::kOutOfLimits, j,
           "measured at " + base::FormatFixed(q * kDegPerRad, 1) +
               " deg, outside its soft limits [" + base::FormatFixed(config_.soft_lower_deg[j], 1) +
               ", " + base::FormatFixed(config_.soft_upper_deg[j], 1) +
               "] deg; move it inside by hand and start again");
    }
  }
  omega_cmd_.setZero();
  for (int j = 0; j < sim2d::kNumJoints; ++j) controller_.ResetJoint(j, feedback_[j].q_rad);
  missed_in_a_row_.fill(0);
  // From here each reply is matched to the command it answers, starting from the link's delay.
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    unanswered_[j].clear();
    answered_[j] = SentFrame{Clock::now(), static_cast<int64_t>(counters_.steps) - 1};
    matched_latency_s_[j] = first_reply_latency_s_[j].value_or(0.0);
  }
  deadline_ = Clock::now();
  UpdateState();
  state_.t_s = 0.0;
}

void CanLimb::Reset(const sim2d::JointVector& q_home_rad) {
  if (stopped_) throw *stopped_;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (!(q_home_rad[j] >= lower_rad_[j] && q_home_rad[j] <= upper_rad_[j])) {
      throw std::runtime_error("CanLimb::Reset: home posture " + JointName(j) + " = " +
                               base::FormatFixed(q_home_rad[j] * kDegPerRad, 1) +
                               " deg is outside its soft limits [" +
                               base::FormatFixed(config_.soft_lower_deg[j], 1) + ", " +
                               base::FormatFixed(config_.soft_upper_deg[j], 1) + "] deg");
    }
  }
  Start();
  GAITLAB_DEMAND(lifecycle_ != LimbLifecycle::kStopped && "CanLimb::Reset after Shutdown");
  // Homing: a proportional move, capped in speed, through the normal (safe) control step.
  lifecycle_ = LimbLifecycle::kEnabled;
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
           base::FormatFixed(worst_error * kDegPerRad, 1) + " deg from home after " +
               base::FormatFixed(config_.homing_timeout_s, 1) + " s");
    }
    const double cap = config_.homing_speed_rad_s;
    Command((config_.homing_gain_1_s * error).cwiseMax(-cap).cwiseMin(cap));
    Advance();
  }
  lifecycle_ = LimbLifecycle::kRunning;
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
  return timing_.Summary(counters_.replies_missed, counters_.replies_rejected, counters_.overruns);
}

void CanLimb::SendCommands() {
  const Clock::time_point now = Clock::now();
  double longest_s = 0.0;
  int longest_joint = -1;
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (!last_command_sent_[j]) continue;  // limp since 'enter motor mode' until its first
    const double gap_s = Seconds(now - *last_command_sent_[j]);
    if (longest_joint < 0 || gap_s > longest_s) {
      longest_s = gap_s;
      longest_joint = j;
    }
  }
  if (longest_joint >= 0) {
    timing_.AddCommandGap(longest_s);
    if (longest_s > config_.drive_watchdog_s) {
      Stop(StopCause::kDriveWatchdog, -1,
           "no command for " + base::FormatFixed(longest_s * kMsPerS, 1) +
               " ms, over the motors' watchdog of " +
               base::FormatFixed(config_.drive_watchdog_s * kMsPerS, 1) +
               " ms (real.drive_watchdog_s): the motors went limp meanwhile; the control loop "
               "itself was paused (a loaded machine, SIGSTOP, a debugger), see the command gap "
               "beside the jitter");
    }
  }
  if (!bus_.SendBatch(last_frames_)) Stop(StopCause::kWriteFailed, -1, bus_.last_error());
  last_command_sent_.fill(now);
  if (protocol_->feedback_mode() == FeedbackMode::kReplyPerCommand) {
    for (auto& frames : unanswered_)
      frames.push_back(SentFrame{now, static_cast<int64_t>(counters_.steps)});
  }
}

void CanLimb::Advance() {
  if (stopped_) throw *stopped_;
  GAITLAB_DEMAND((lifecycle_ == LimbLifecycle::kEnabled || lifecycle_ == LimbLifecycle::kRunning) &&
                 "CanLimb::Advance before Start/Reset or after Shutdown");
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

  // Command: the safety layer, then the host's law (SimLimb's) per joint, in motor terms, from
  // the readings the poll brought in.
  const double dt = model_.control_period_s;
  safe_omega_ = SafeOmega(omega_cmd_);
  const sim2d::JointVector lower = Eigen::Map<const sim2d::JointVector>(lower_rad_.data());
  const sim2d::JointVector upper = Eigen::Map<const sim2d::JointVector>(upper_rad_.data());
  sim2d::JointVector q;
  for (int j = 0; j < sim2d::kNumJoints; ++j) q[j] = feedback_[j].q_rad;
  const sim2d::ImpedanceCommands laws = controller_.Step(
      safe_omega_, q, dynamics_.BiasTorques(state_.q_rad, state_.omega_rad_s), lower, upper);
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    last_sent_[j] = laws[j];
    bool nudged = false;
    last_frames_[j] = protocol_->CommandFrame(j, laws[j], &nudged);
    if (nudged) ++counters_.nudged_commands;
  }
  step_send_time_ = Clock::now();
  SendCommands();
  awaiting_reply_.fill(true);
  fresh_this_step_.fill(false);

  // Collect the replies until the poll, poll (the same command again: its replies are the next
  // command's readings), collect until the deadline; then the step's feedback is judged. A drive
  // with cyclic feedback needs no poll: its readings come on their own.
  if (config_.poll_lead_s > 0 && protocol_->feedback_mode() == FeedbackMode::kReplyPerCommand) {
    Pump(deadline_ - std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(config_.poll_lead_s)));
    SendCommands();
  }
  Pump(deadline_);
  timing_.AddJitter(Seconds(Clock::now() - deadline_));
  ++counters_.steps;
  CheckStale();
  UpdateState();
  state_.t_s += dt;
}

}  // namespace hw
