#pragma once
/// The real limb (DESIGN §8): three MIT-protocol motors on a CAN bus behind the `sim2d::Limb`
/// interface, with the safety layer always on.
///
/// Joint ↔ motor: θ_joint = direction·p_motor/gear_ratio + zero_offset, so ω_joint =
/// direction·v/gear_ratio and τ_joint = direction·gear_ratio·τ_motor. The velocity law is the one
/// SimLimb's servo uses (sim2d::VelocityServoStep): the position reference integrates the
/// speed command, p_ref += ω_cmd·dt (kept within the soft limits and, as in SimLimb, within
/// windup_limit_factor·torque_limit/kp of the joint), and each control step sends the MIT command
/// (p_ref, ω_cmd, kp, kd, τ_ff) with τ_ff the reference mechanics' bias torque when
/// bias_feedforward is on. kp = 0 (the default) is pure velocity mode, τ = kd·(ω_cmd − ω) + τ_ff;
/// p_ref then just follows the measured angle.
///
/// Safety: every speed is clamped to velocity_limit_rad_s; a joint is never commanded further into
/// a soft limit (at or over one it may only move away); stale feedback (a motor that left
/// stale_periods commands in a row unanswered: at the end of that step its newest reply is more
/// than stale_periods periods old), an error frame, bus-off, a failed write, a motor fault code or
/// a stop request (SIGINT/SIGTERM through InstallStopSignalHandlers) stops the limb: zero velocity
/// is sent, held for stop_hold_s, motor mode is exited, and hw::LimbStopped is thrown naming the
/// cause and joint.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hw/can_bus.h"
#include "hw/mit_protocol.h"
#include "sim2d/actuator.h"
#include "sim2d/dynamics.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"

namespace hw {

/// One joint's motor on the bus and how it is mounted. Keys of the experiment file's
/// `real.joints[i]` (the emulator uses the same mounting and ignores the soft limits).
struct JointCanConfig {
  /// The motor's CAN id (its replies carry it in byte 0). Range [1, 255], unique, not the master
  /// id.
  uint32_t can_id = 1;
  /// +1 when the motor's positive direction is the joint's (counter-clockwise), −1 when opposite.
  int direction = 1;
  /// Motor output angle per joint angle (an external reduction after the motor's own gearbox).
  /// Range [0.01, 1000].
  double gear_ratio = 1.0;
  /// Joint angle at which the motor reads zero, rad. Range [-2π, 2π].
  double zero_offset_rad = 0.0;
  /// Soft limits of the joint angle, degrees: never commanded past. Each in [-180, 180], lower <
  /// upper. Defaults sit 5° inside the sim's joint limits.
  double soft_lower_deg = -85.0;
  double soft_upper_deg = 115.0;
  /// The motor's fixed-point ranges.
  MotorModel motor;

  /// @throws std::invalid_argument naming `prefix.field` and its allowed range.
  void Validate(const std::string& prefix) const;
};

/// The default joints: CAN ids 1, 2, 3, direct drive, soft limits 5° inside LimbConfig's limits.
std::array<JointCanConfig, sim2d::kNumJoints> DefaultJointCanConfigs();

/// Joint angle (rad) for a motor position (rad): direction·p/gear_ratio + zero_offset.
double JointAngleFromMotor(const JointCanConfig& joint, double p_motor_rad);
/// Motor position (rad) for a joint angle (rad): the inverse of JointAngleFromMotor.
double MotorPositionFromJoint(const JointCanConfig& joint, double q_rad);
/// A joint-side MIT-law command in the motor's terms: speeds scale by direction·gear_ratio, gains
/// by 1/gear_ratio², torques by direction/gear_ratio.
MitCommand MotorCommandFromJoint(const JointCanConfig& joint, const sim2d::ImpedanceCommand& c);
/// A motor-side command in the joint's terms (the inverse map).
sim2d::ImpedanceCommand JointCommandFromMotor(const JointCanConfig& joint, const MitCommand& c);

/// Everything CanLimb needs. Keys of the experiment file's `real` section.
struct CanLimbConfig {
  std::array<JointCanConfig, sim2d::kNumJoints> joints = DefaultJointCanConfigs();
  /// CAN id the motors reply to (the MIT firmware's CAN_MASTER). Range [0, 0x7FF].
  uint32_t master_can_id = 0;
  /// Control period, s: one Advance lasts this long (the experiment's sim.control_period_s).
  /// Range [0.001, 0.1].
  double control_period_s = 0.01;
  /// Speed clamp on every command, rad/s. Range (0, 100].
  double velocity_limit_rad_s = 5.0;
  /// Joint-side position gain of the velocity law, N·m/rad; 0 = pure velocity mode. Range [0, the
  /// motor model's kp_max / gear_ratio²].
  std::array<double, sim2d::kNumJoints> kp_nm_per_rad{0.0, 0.0, 0.0};
  /// Joint-side velocity gain, N·m·s/rad. Range (0, the motor model's kd_max / gear_ratio²].
  std::array<double, sim2d::kNumJoints> kd_nm_s_per_rad{4.0, 4.0, 4.0};
  /// Send the reference mechanics' bias torque (gravity, Coriolis, load) as τ_ff, as SimLimb does.
  bool bias_feedforward = true;
  /// With kp > 0, |p_ref − θ| is kept within this multiple of torque_limit / kp (SimLimb's rule).
  /// Range [1, 100].
  double windup_limit_factor = 1.0;
  /// The limb and load, for forward kinematics and the feed-forward model.
  sim2d::LimbConfig limb;
  sim2d::LoadConfig load;
  /// Gravity for the feed-forward model, m/s². Range [0, 50].
  double gravity_m_s2 = 9.81;
  /// A motor that leaves this many commands in a row unanswered (its feedback then older than this
  /// many control periods) stops the limb. Range [1, 100].
  int stale_periods = 3;
  /// How long startup waits for every motor to answer "enter motor mode", s. Range (0, 10].
  double startup_timeout_s = 0.5;
  /// Speed cap of the homing move in Reset, rad/s. Range (0, velocity_limit_rad_s].
  double homing_speed_rad_s = 0.5;
  /// Homing speed per radian of error, 1/s (then capped). Range (0, 100].
  double homing_gain_1_s = 4.0;
  /// Homing ends when every joint is within this of the home posture, degrees. Range (0, 10].
  double homing_tolerance_deg = 0.5;
  /// Homing that takes longer stops the limb, s. Range (0, 600].
  double homing_timeout_s = 20.0;
  /// Zero velocity is held this long before motor mode is exited on a stop, s. Range [0, 1].
  double stop_hold_s = 0.01;
  /// A reply whose angle moved further since the previous reply than the motor's speed range
  /// allows, plus this margin, is dropped as garbled, rad. Range [0, 10].
  double reply_jump_margin_rad = 0.02;

  /// @throws std::invalid_argument naming the field (real.*) and its allowed range.
  void Validate() const;
};

/// Why the limb stopped.
enum class StopCause {
  kStopRequest,    ///< SIGINT/SIGTERM or the stop flag
  kStaleFeedback,  ///< a motor's feedback is older than stale_periods control periods
  kErrorFrame,     ///< the controller reported an error frame
  kBusOff,         ///< the controller went bus-off
  kWriteFailed,    ///< a frame could not be sent
  kSilentMotor,    ///< a motor did not answer at startup
  kOutOfLimits,    ///< at startup a joint is outside its soft limits
  kMotorFault,     ///< a motor's reply carried a non-zero error code
  kHomingTimeout,  ///< the homing move did not reach the home posture in time
};

const char* ToString(StopCause cause);

/// The limb stopped (after sending zero velocity and exiting motor mode). what() names the cause,
/// the joint (J1–J3 and its CAN id) when one is to blame, and the bus.
class LimbStopped : public std::runtime_error {
 public:
  LimbStopped(StopCause cause, int joint, const std::string& message)
      : std::runtime_error(message), cause_(cause), joint_(joint) {}
  StopCause cause() const { return cause_; }
  /// The joint to blame, 0-based, or −1.
  int joint() const { return joint_; }

 private:
  StopCause cause_;
  int joint_;
};

/// The process-wide stop flag that SIGINT and SIGTERM set (lock-free, async-signal-safe).
std::atomic<bool>& StopRequested();
/// Installs SIGINT and SIGTERM handlers that set StopRequested() and record the signal. Each
/// handler fires once (SA_RESETHAND): a second Ctrl-C kills a hung program the default way.
void InstallStopSignalHandlers();
/// The signal that set the flag (0 if none or set by hand), for messages.
int StopSignal();
/// Clears the flag and the recorded signal (tests, or a program that handles a stop and goes on).
void ClearStopRequest();

/// Puts the calling thread under SCHED_FIFO at `priority` (1–99) and, with lock_memory, locks the
/// process's memory (mlockall), as a control loop on the robot's computer should run: on a loaded
/// machine the default scheduler delays 100 Hz wake-ups by milliseconds. Returns "" on success,
/// else what failed (the thread is then unchanged, or FIFO without locked memory).
std::string RequestRealtimeScheduling(int priority, bool lock_memory = true);

/// Percentiles of a set of samples, in the samples' unit.
struct Percentiles {
  size_t count = 0;
  double p50 = 0.0, p95 = 0.0, p99 = 0.0, max = 0.0;
};

/// Nearest-rank percentiles of `samples` (all zero when empty).
Percentiles ComputePercentiles(std::vector<double> samples);

/// What the control loop has counted.
struct CanLimbCounters {
  uint64_t steps = 0;               ///< control steps (Advance calls, homing included)
  uint64_t replies = 0;             ///< replies accepted
  uint64_t replies_rejected = 0;    ///< replies dropped as garbled: short, unknown id, implausible
  uint64_t replies_missed = 0;      ///< joint-steps that ended without a fresh reply
  uint64_t frames_ignored = 0;      ///< frames not addressed to the master id
  uint64_t late_starts = 0;         ///< Advance called over a period late: the schedule restarted
  uint64_t overruns = 0;            ///< steps whose deadline had passed before waiting began
  uint64_t nudged_commands = 0;     ///< commands moved off a special frame's bytes
  uint64_t nonfinite_commands = 0;  ///< non-finite speeds replaced by 0
  /// Per joint: steps on which a command into a soft limit was cut back.
  std::array<uint64_t, sim2d::kNumJoints> limit_suppressions{};
};

/// The real limb. Not thread-safe; the bus must outlive it.
class CanLimb final : public sim2d::Limb {
 public:
  /// Validates the config; does no I/O. `stop_flag` is checked at every step and while waiting
  /// (default: the signal-driven StopRequested()).
  /// @throws std::invalid_argument for a bad config.
  CanLimb(const CanLimbConfig& config, CanBus& bus,
          const std::atomic<bool>* stop_flag = &StopRequested());
  /// Sends zero velocity and exits motor mode if still in motor mode (never throws).
  ~CanLimb() override;
  CanLimb(const CanLimb&) = delete;
  CanLimb& operator=(const CanLimb&) = delete;

  /// Enters motor mode on every motor, waits for each one's reply and checks the measured angles
  /// against the soft limits. Reset calls it when needed.
  /// @throws LimbStopped (kSilentMotor naming the joint and CAN id, kOutOfLimits, …).
  void Start();
  /// Starts if needed, then moves to q_home at no more than homing_speed_rad_s and restarts time.
  /// @throws std::runtime_error if q_home is outside the soft limits; LimbStopped on any stop.
  void Reset(const sim2d::JointVector& q_home_rad) override;
  /// The joint speeds (rad/s) for the next Advance; the safety layer filters them there.
  void Command(const sim2d::JointVector& omega_cmd_rad_s) override;
  /// Sends one command per motor and waits for the control step's absolute deadline, collecting
  /// replies. @throws LimbStopped on any stop condition.
  void Advance() override;
  const sim2d::LimbState& state() const override { return state_; }
  double control_period_s() const override { return config_.control_period_s; }
  /// A real limb only records where the ramp is.
  void PlaceRamp(std::optional<sim2d::RampPlacement> ramp) override { ramp_ = ramp; }
  const std::optional<sim2d::RampPlacement>& ramp() const { return ramp_; }

  /// Holds the limb where it is (zero speed, every control period, all safety checks on) until
  /// `release` is set, e.g. while `--step` waits for Enter: the motors are commanded throughout, so
  /// firmware that goes limp without commands does not drop the limb. The state's time and the
  /// speed command are left as they were. @throws LimbStopped as Advance.
  void HoldUntil(const std::atomic<bool>& release);
  /// Stops the limb on the caller's behalf (zero velocity, exit motor mode); no throw.
  void Shutdown();

  bool in_motor_mode() const { return in_motor_mode_; }
  const CanLimbConfig& config() const { return config_; }
  const CanLimbCounters& counters() const { return counters_; }
  /// The last MIT command sent to each motor (motor side, before quantisation).
  const std::array<MitCommand, sim2d::kNumJoints>& last_commands() const { return last_sent_; }
  /// The speed command after the safety layer, as last sent, rad/s.
  const sim2d::JointVector& safe_omega_rad_s() const { return safe_omega_; }
  /// Latest temperature each motor reported (8-byte replies), °C.
  const std::array<std::optional<int>, sim2d::kNumJoints>& temperatures_c() const {
    return temperature_c_;
  }
  /// Loop jitter: how late each step's wait ended after its deadline, s.
  Percentiles jitter_s() const { return ComputePercentiles(jitter_samples_s_); }
  /// Command-to-reply latency, s: the first reply of each motor after each command.
  Percentiles latency_s() const { return ComputePercentiles(latency_samples_s_); }
  /// One line for the log: jitter and latency percentiles, missed and rejected replies.
  std::string TimingSummary() const;
  const std::vector<double>& jitter_samples_s() const { return jitter_samples_s_; }
  const std::vector<double>& latency_samples_s() const { return latency_samples_s_; }

 private:
  using Clock = std::chrono::steady_clock;

  struct JointFeedback {
    bool valid = false;
    Clock::time_point time{};
    double q_rad = 0.0, omega_rad_s = 0.0, tau_nm = 0.0;
  };

  [[noreturn]] void Stop(StopCause cause, int joint, const std::string& detail);
  // Returns false if the bus refused a frame.
  bool SendZeroVelocityAndExit();
  CanFrame SpecialFrame(int joint, MitSpecial special) const;
  bool SendSpecialToAll(MitSpecial special);
  void CheckStopFlag();
  // Receives and handles frames until `until`.
  void Pump(Clock::time_point until);
  // Stops the limb if a motor has left stale_periods commands in a row unanswered.
  void CheckStale();
  void HandleFrame(const CanFrame& frame, Clock::time_point now);
  sim2d::JointVector SafeOmega(const sim2d::JointVector& omega_cmd);
  void UpdateState();
  std::string JointName(int joint) const;

  CanLimbConfig config_;
  CanBus& bus_;
  const std::atomic<bool>* stop_flag_;
  sim2d::LimbDynamics dynamics_;
  Clock::duration period_;
  std::array<double, sim2d::kNumJoints> lower_rad_{}, upper_rad_{};

  bool started_ = false;
  bool in_motor_mode_ = false;
  std::optional<LimbStopped> stopped_;
  Clock::time_point deadline_{};
  Clock::time_point step_send_time_{};
  std::array<bool, sim2d::kNumJoints> awaiting_reply_{};
  std::array<bool, sim2d::kNumJoints> fresh_this_step_{};
  std::array<int, sim2d::kNumJoints> missed_in_a_row_{};
  std::array<JointFeedback, sim2d::kNumJoints> feedback_{};
  std::array<std::optional<int>, sim2d::kNumJoints> temperature_c_{};
  sim2d::JointVector omega_cmd_ = sim2d::JointVector::Zero();
  sim2d::JointVector safe_omega_ = sim2d::JointVector::Zero();
  sim2d::JointVector p_ref_ = sim2d::JointVector::Zero();
  std::array<MitCommand, sim2d::kNumJoints> last_sent_{};
  sim2d::LimbState state_;
  std::optional<sim2d::RampPlacement> ramp_;
  CanLimbCounters counters_;
  std::vector<double> jitter_samples_s_;
  std::vector<double> latency_samples_s_;
};

}  // namespace hw
