#pragma once
/// The real limb (docs/design.md §8): three motors on a CAN bus behind the `sim2d::Limb`
/// interface, with the safety layer always on. What the frames mean is the motors' protocol
/// (hw::MotorProtocol; MIT by default); CanLimb keeps the safety rules, the real-time schedule and
/// the lifecycle.
///
/// The motors, their mounting on the joints and the velocity law are the motor section's
/// (sim2d::MotorConfig), the very ones SimLimb simulates: each control step the host's law
/// (sim2d::MotorController, the reference kept within the soft limits) turns the speed command into
/// impedance command (p_ref, ω_cmd, kp, kd, τ_ff), τ_ff the controller model's bias torque. The
/// command answers fresh readings: poll_lead_s before each command the previous one is sent again
/// (to a protocol that replies per command), and its replies are the state the new command is
/// computed from (what motor.latency_s models).
///
/// A drive with cyclic feedback (ODrive) is stale when its newest reading is more than
/// stale_periods of the longer of the control period and its reading period old.
///
/// Safety: every speed is clamped to velocity_limit_rad_s; a joint is never commanded further into
/// a soft limit (at or over one it may only move away); a reply whose angle jumped further than the
/// limb can turn (velocity_limit_rad_s + reply_speed_margin_rad_s) is dropped as garbled. Stale
/// feedback (a motor that left stale_periods commands in a row unanswered: at the end of that step
/// its newest reply is more than stale_periods periods old), an error frame, bus-off, a failed
/// write, any non-zero error code of a motor, a motor temperature at temperature_limit_c or below
/// the sensor's range, a joint measured past a soft limit by more than soft_limit_tolerance_deg
/// (homing included), a reported angle that parts from the integrated reported speed by more than
/// drift_tolerance_deg within drift_window_s (a drifting encoder, homing included), a first reply
/// after 'enter motor mode' later than stale_periods periods (a link that delays every reply), a
/// drive with status frames (ODrive's heartbeat) whose newest is more than stale_periods of their
/// periods old or names an error, or a stop request (the signals of InstallStopSignalHandlers)
/// stops the limb: zero velocity is sent,
/// held for stop_hold_s, motor mode is exited (the protocol's disable frames), and hw::LimbStopped
/// is thrown naming the cause and joint. A gap between two commands to a motor longer than
/// drive_watchdog_s (the loop itself paused: a loaded machine, SIGSTOP) means its firmware went
/// limp meanwhile: the limb stops without commanding the motors again (the disable frames only).
/// From entering motor mode to exiting it, the same stop is armed as the process's emergency stop
/// (hw/emergency_stop.h), for a crash.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "base/fields.h"
#include "hw/can_bus.h"
#include "hw/can_limb_config.h"
#include "hw/loop_timing.h"
#include "hw/motor_bus.h"
#include "hw/motor_protocol.h"
#include "hw/stop_signal.h"
#include "sim2d/dynamics.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"

namespace hw {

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
  kTemperature,    ///< a motor reported temperature_limit_c or more, or an impossible reading
  kSoftLimit,      ///< a joint was measured past a soft limit by more than the tolerance
  kDriveWatchdog,  ///< no command for longer than the drives' watchdog: the motors went limp
  kEncoderDrift,   ///< a reported angle parted from the integrated reported speed
  kHeartbeatLost,  ///< a drive's status frames (ODrive's heartbeat) stopped coming
};
inline constexpr int kNumStopCauses = static_cast<int>(StopCause::kHeartbeatLost) + 1;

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

/// Where a CanLimb is in its life, named as ros2_control names a hardware component's states.
/// Unconfigured → enabled (Start) → running (Reset's homing done) → stopping → stopped; Reset
/// homes again from running through enabled.
enum class LimbLifecycle {
  kUnconfigured,  ///< built, no frame sent: the motors are as they were
  kEnabled,       ///< the motors in their closed loop, the emergency stop armed: the startup
                  ///< checks and the homing move, the caller's commands not yet in control
  kRunning,       ///< homed: the caller's commands drive the limb
  kStopping,      ///< zero velocity sent and held, the disable frames next
  kStopped,       ///< the motors disabled, by a stop (LimbStopped) or by Shutdown
};

const char* ToString(LimbLifecycle lifecycle);

/// What the control loop has counted.
struct CanLimbCounters {
  uint64_t steps{0};               ///< control steps (Advance calls, homing included)
  uint64_t replies{0};             ///< replies accepted
  uint64_t replies_rejected{0};    ///< replies dropped as garbled: short, unknown id, implausible
  uint64_t replies_missed{0};      ///< joint-steps that ended without a fresh reply
  uint64_t frames_ignored{0};      ///< frames not addressed to the master id
  uint64_t late_starts{0};         ///< Advance called over a period late: the schedule restarted
  uint64_t overruns{0};            ///< steps whose deadline had passed before waiting began
  uint64_t nudged_commands{0};     ///< commands moved off a special frame's bytes
  uint64_t nonfinite_commands{0};  ///< non-finite speeds replaced by 0
  uint64_t warnings{0};            ///< warnings given (SetWarningSink)
  /// Per joint: steps on which a command into a soft limit was cut back.
  std::array<uint64_t, sim2d::kNumJoints> limit_suppressions{};
};

/// The real limb. Not thread-safe; the bus must outlive it.
class CanLimb final : public sim2d::Limb {
 public:
  /// Where warnings go (a motor getting hot), one line each.
  using WarningSink = std::function<void(const std::string&)>;

  /// Checks the config and the model (base::Check; a control period within [kMinControlPeriod_s,
  /// kMaxControlPeriod_s] and longer than the poll lead); does no I/O. `stop_flag` is checked at
  /// every step and while waiting (default: the signal-driven StopRequested()). `protocol` is what
  /// the motors speak (default: MakeMotorProtocol(config.bus, model.motor)).
  /// @throws base::InvalidField or std::invalid_argument for a bad config.
  CanLimb(const CanLimbConfig& config, const LimbModel& model, CanBus& bus,
          const std::atomic<bool>* stop_flag = &StopRequested(),
          std::unique_ptr<const MotorProtocol> protocol = nullptr);
  /// Sends zero velocity and exits motor mode if still in motor mode (never throws).
  ~CanLimb() override;
  CanLimb(const CanLimb&) = delete;
  CanLimb& operator=(const CanLimb&) = delete;

  /// Unconfigured → enabled: enters motor mode on every motor, waits for each one's reply and
  /// checks the measured angles against the soft limits. Reset calls it when needed; once the limb
  /// has left the unconfigured state it does nothing (a stop's LimbStopped is thrown again).
  /// @throws LimbStopped (kSilentMotor naming the joint and CAN id, kOutOfLimits, …).
  void Start();
  /// Starts if needed, then (enabled) moves to q_home at no more than homing_speed_rad_s, restarts
  /// time and is running.
  /// @throws std::runtime_error if q_home is outside the soft limits; LimbStopped on any stop.
  void Reset(const sim2d::JointVector& q_home_rad) override;
  /// The joint speeds (rad/s) for the next Advance; the safety layer filters them there.
  void Command(const sim2d::JointVector& omega_cmd_rad_s) override;
  /// The motors' reference (p_ref, ω_ref, τ_ff per joint) for every Advance until Command or Reset;
  /// the safety layer filters it there: ω_ref as a speed command, p_ref within the soft limits and
  /// the windup band around the measured angle.
  void CommandReference(const sim2d::JointReference& reference) override;
  /// Sends one command per motor and waits for the control step's absolute deadline, collecting
  /// replies. Enabled or running only (demanded). @throws LimbStopped on any stop condition.
  void Advance() override;
  const sim2d::LimbState& state() const override { return state_; }
  double control_period_s() const override { return model_.control_period_s; }
  /// A real limb only records where the ramp is.
  void PlaceRamp(std::optional<sim2d::RampPlacement> ramp) override { ramp_ = ramp; }
  const std::optional<sim2d::RampPlacement>& ramp() const { return ramp_; }

  /// Holds the limb where it is (zero speed, every control period, all safety checks on) until
  /// `release` is set, e.g. while `--step` waits for Enter: the motors are commanded throughout, so
  /// firmware that goes limp without commands does not drop the limb. The state's time and the
  /// command (a speed or a reference) are left as they were. @throws LimbStopped as Advance.
  void HoldUntil(const std::atomic<bool>& release);
  /// Stops the limb on the caller's behalf (zero velocity, exit motor mode: stopped); no throw.
  void Shutdown();
  /// Sends warnings to `sink` (by default they are only counted).
  void SetWarningSink(WarningSink sink) { warn_ = std::move(sink); }

  LimbLifecycle lifecycle() const { return lifecycle_; }
  /// Enabled, running or stopping: the motors may be in their closed loop.
  bool in_motor_mode() const;
  const MotorProtocol& protocol() const { return *protocol_; }
  const CanLimbConfig& config() const { return config_; }
  /// The limb model it was built with (the motor section: ranges and mounting).
  const LimbModel& model() const { return model_; }
  const CanLimbCounters& counters() const { return counters_; }
  /// The last command sent to each motor (joint side, before the wire's quantisation).
  const sim2d::ImpedanceCommands& last_commands() const { return last_sent_; }
  /// The speed command after the safety layer, as last sent, rad/s.
  const sim2d::JointVector& safe_omega_rad_s() const { return safe_omega_; }
  /// Latest temperature each motor reported (8-byte replies), °C.
  const std::array<std::optional<int>, sim2d::kNumJoints>& temperatures_c() const {
    return temperature_c_;
  }
  /// Highest temperature each motor reported, °C.
  const std::array<std::optional<int>, sim2d::kNumJoints>& max_temperatures_c() const {
    return max_temperature_c_;
  }
  /// Loop jitter (how late each step's wait ended after its deadline), the gaps between commands
  /// (the longest of the three motors at each send) and command-to-reply latency: each reply timed
  /// from the frame it answers (a protocol that replies per command; see MatchReply), each cyclic
  /// drive's first reading after each command.
  const LoopTiming& timing() const { return timing_; }
  /// Each motor's first reply after the 'enter motor mode' frame it answers, s: at startup nothing
  /// else is in flight, so the replies are matched to the frames by count (a motor that was not
  /// listening yet lost the first ones), and this is the link's own delay.
  const std::array<std::optional<double>, sim2d::kNumJoints>& first_reply_latency_s() const {
    return first_reply_latency_s_;
  }
  /// One line for the log: jitter, command gap and latency percentiles, missed and rejected
  /// replies.
  std::string TimingSummary() const;

 private:
  using Clock = std::chrono::steady_clock;

  struct JointFeedback {
    bool valid = false;
    Clock::time_point time{};
    double q_rad = 0.0, omega_rad_s = 0.0, tau_nm = 0.0;
  };

  [[noreturn]] void Stop(StopCause cause, int joint, const std::string& detail);
  // Enabled/running/stopping → stopped: zero velocity held for stop_hold_s, then the disable
  // frames; without `hold` (limp motors) the disable frames only. Returns false if the bus refused
  // a frame.
  bool SendZeroVelocityAndExit(bool hold = true);
  // Sends this step's commands (the command, or the poll), after checking each motor's gap since
  // its last command against the drives' watchdog.
  void SendCommands();
  // Zero velocity under the normal law at the joints' angles `q` with feed-forward `bias`; the
  // joint-side commands go to `*commands` when given.
  std::array<CanFrame, sim2d::kNumJoints> ZeroVelocityFrames(
      const sim2d::JointVector& q, const sim2d::JointVector& bias,
      sim2d::ImpedanceCommands* commands = nullptr) const;
  // Every motor's disable frames, joint by joint.
  std::vector<CanFrame> DisableFrames() const;
  void CheckStopFlag();
  // Receives and handles frames until `until`, with the soft limits checked on every reading.
  void Pump(Clock::time_point until);
  // Stops the limb if a motor's newest reading answers a command stale_periods or more steps old
  // (a protocol that replies per command), or if it has had no reading for stale_periods steps in
  // a row (cyclic feedback).
  void CheckStale();
  // A reply per command: the frame to `joint` that a reply arriving at `now` answers, taken off
  // the motor's unanswered frames, or none (every frame answered already).
  struct SentFrame {
    Clock::time_point time;
    int64_t step;  // counters_.steps when it was sent
  };
  std::optional<SentFrame> MatchReply(int joint, Clock::time_point now);
  // Handles one frame; returns the joint whose reading it accepted, if any.
  std::optional<int> HandleFrame(const CanFrame& frame, Clock::time_point now);
  // A drive's status frame: it is alive; a fault in it stops the limb.
  void HandleStatus(int joint, const MotorReading& status, Clock::time_point now);
  void CheckTemperature(int joint, int temperature_c);
  void CheckSoftLimits(int joint);
  // The reading `reading` at `now` against the one before it (`previous`): the reported angle must
  // move as the reported speed integrates, within drift_tolerance_deg over drift_window_s.
  void CheckDrift(int joint, const JointFeedback& previous, double q_rad, double omega_rad_s,
                  Clock::time_point now);
  sim2d::JointVector SafeOmega(const sim2d::JointVector& omega_cmd);
  void UpdateState();
  std::string JointName(int joint) const;

  CanLimbConfig config_;
  LimbModel model_;
  CanBus& bus_;
  const std::atomic<bool>* stop_flag_;
  std::unique_ptr<const MotorProtocol> protocol_;
  sim2d::LimbDynamics dynamics_;
  Clock::duration period_;
  std::array<double, sim2d::kNumJoints> lower_rad_{}, upper_rad_{};

  LimbLifecycle lifecycle_{LimbLifecycle::kUnconfigured};
  std::optional<LimbStopped> stopped_;  // why the limb stopped, when a stop condition did it
  Clock::time_point deadline_{};
  Clock::time_point step_send_time_{};
  std::array<bool, sim2d::kNumJoints> awaiting_reply_{};
  std::array<bool, sim2d::kNumJoints> fresh_this_step_{};
  std::array<int, sim2d::kNumJoints> missed_in_a_row_{};
  std::array<JointFeedback, sim2d::kNumJoints> feedback_{};
  // When each drive's status (heartbeat) came last, or when its enable was sent before it did.
  std::array<Clock::time_point, sim2d::kNumJoints> status_time_{};
  std::array<bool, sim2d::kNumJoints> status_seen_{};
  std::array<std::optional<int>, sim2d::kNumJoints> temperature_c_{};
  std::array<std::optional<int>, sim2d::kNumJoints> max_temperature_c_{};
  std::array<bool, sim2d::kNumJoints> warned_hot_{};
  // The drives' watchdog: when each motor got its last command, once it got one.
  std::array<std::optional<Clock::time_point>, sim2d::kNumJoints> last_command_sent_{};
  // Startup's matching: when each 'enter motor mode' went to each motor, the readings each motor
  // sent back meanwhile, and when the first came.
  std::array<std::vector<Clock::time_point>, sim2d::kNumJoints> enables_sent_{};
  std::array<int, sim2d::kNumJoints> startup_readings_{};
  std::array<std::optional<Clock::time_point>, sim2d::kNumJoints> first_reading_time_{};
  std::array<std::optional<double>, sim2d::kNumJoints> first_reply_latency_s_{};
  // After startup (a reply per command): each motor's frames not answered yet, oldest first; the
  // frame its newest accepted reading answers (step −1 before the first step: startup's); the
  // latency of its last matched reply, s.
  std::array<std::deque<SentFrame>, sim2d::kNumJoints> unanswered_{};
  std::array<SentFrame, sim2d::kNumJoints> answered_{};
  std::array<double, sim2d::kNumJoints> matched_latency_s_{};
  // Per joint: reported angle change less integrated reported speed, in an exponential window,
  // and the speed of the reading before the previous one (NaN: none yet).
  std::array<double, sim2d::kNumJoints> drift_residual_rad_{};
  std::array<double, sim2d::kNumJoints> drift_omega_before_rad_s_{};
  WarningSink warn_;
  sim2d::JointVector omega_cmd_ = sim2d::JointVector::Zero();
  std::optional<sim2d::JointReference> reference_;  // the controller's, instead of omega_cmd_
  sim2d::JointVector safe_omega_ = sim2d::JointVector::Zero();
  sim2d::MotorController controller_;
  std::array<CanFrame, sim2d::kNumJoints> last_frames_{};
  sim2d::ImpedanceCommands last_sent_{};
  sim2d::LimbState state_;
  std::optional<sim2d::RampPlacement> ramp_;
  CanLimbCounters counters_;
  LoopTiming timing_;
};

}  // namespace hw
