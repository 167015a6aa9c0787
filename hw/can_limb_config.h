#pragma once
/// What the real limb is configured with (docs/design.md §8): the experiment file's `real`
/// section and the limb model the experiment's other sections fill. Config structs only:
/// experiment files and --list-keys read them without the bus, the threads or the safety layer of
/// hw/can_limb.h.

#include <array>

#include "base/fields.h"
#include "hw/motor_bus.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"

namespace hw {

/// What CanLimb knows of the limb it drives besides the bus: its geometry and load as the
/// controller models them (forward kinematics, the feed-forward), its motors, gravity and the
/// control period. Not keys of their own: the experiment's limb, load, motor, terrain and sim
/// sections fill it.
struct LimbModel {
  sim2d::LimbConfig limb;
  sim2d::LoadConfig load;
  sim2d::MotorConfig motor;
  double gravity_m_s2{9.81};
  double control_period_s{0.01};
};

/// The control periods a real limb runs at, s: the bus round trip of three motors takes ~0.3 ms.
inline constexpr double kMinControlPeriod_s = 0.001;
inline constexpr double kMaxControlPeriod_s = 0.1;

/// Everything CanLimb needs besides the LimbModel: the experiment file's `real` section.
struct CanLimbConfig {
  MotorBusConfig bus;
  /// Never commanded past. Defaults sit 5° inside LimbConfig's joint limits.
  std::array<double, sim2d::kNumJoints> soft_lower_deg{-85.0, -160.0, -115.0};
  std::array<double, sim2d::kNumJoints> soft_upper_deg{115.0, 0.0, 115.0};
  double velocity_limit_rad_s{5.0};
  /// Each command is computed from replies this fresh: the three polls' round trip (~0.3 ms) and
  /// the loop's jitter fit in it. motor.latency_s (2 ms) is this plus the frames' time.
  double poll_lead_s{0.0015};
  /// A motor that leaves this many commands in a row unanswered (its feedback then older than this
  /// many control periods) stops the limb.
  int stale_periods{3};
  /// The AK80-9's firmware (and the emulator's model, emulator.limp_timeout_s) goes limp when no
  /// command came for 25 ms: a longer gap of the host's own (a paused loop) has dropped the limb.
  double drive_watchdog_s{0.025};
  double startup_timeout_s{0.5};
  /// A drive with cyclic feedback (ODrive, CANopen) that was powered up late or is still booting
  /// begins its feedback later than one that answers each frame.
  double cyclic_start_timeout_s{2.0};
  /// At most velocity_limit_rad_s.
  double homing_speed_rad_s{0.5};
  double homing_gain_1_s{4.0};
  double homing_tolerance_deg{0.5};
  double homing_timeout_s{20.0};
  double stop_hold_s{0.01};
  /// Over velocity_limit_rad_s: what a joint may turn faster than it is commanded (gravity, a
  /// load, the servo's lag) before a reply that implies it is taken for a garbled one.
  double reply_speed_margin_rad_s{5.0};
  /// A reply whose angle moved further since the previous reply than velocity_limit_rad_s +
  /// reply_speed_margin_rad_s allows, plus this (quantisation, timing), is dropped as garbled.
  double reply_jump_margin_rad{0.02};
  /// A joint coasts ~1.5° past a soft limit at 1 rad/s before the cut-back command holds it; the
  /// defaults' joint limits lie 5° past the soft limits.
  double soft_limit_tolerance_deg{3.0};
  /// A joint's reported angle is checked against its reported speed, integrated, over a sliding
  /// window (an exponential one of this time constant): an encoder that slips or drifts moves the
  /// one without the other. The speed's quantisation (AK80-9: 24 mrad/s) costs 0.7° over 0.5 s.
  double drift_window_s{0.5};
  double drift_tolerance_deg{3.0};
  /// Below the AK driver's own over-temperature fault.
  double temperature_warn_c{65.0};
  double temperature_limit_c{80.0};
  /// Under the default scheduler a loaded machine delays 100 Hz wake-ups by milliseconds. FIFO
  /// needs root or CAP_SYS_NICE; refused, the run goes on under the default scheduler and says so.
  /// The memory is not locked: mlockall needs a memlock limit that CAP_SYS_NICE alone does not give
  /// (measurements in docs/design.md §8).
  int realtime_priority{0};
  /// A policy is driven only on the drives it was trained for (the same real.protocol) unless
  /// this says their motor model matches.
  bool motor_model_matches{false};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Inline(bus);
    v.Field("soft_lower_deg", soft_lower_deg, "deg", Range::Closed(-180, 180),
            "soft lower joint limits: never commanded past");
    v.Field("soft_upper_deg", soft_upper_deg, "deg", Range::Closed(-180, 180),
            "soft upper joint limits: never commanded past");
    v.Field("velocity_limit_rad_s", velocity_limit_rad_s, "rad/s", Range::LeftOpen(0, 100),
            "speed clamp on every command to the real limb");
    v.Field("poll_lead_s", poll_lead_s, "s", Range::Closed(0, 0.1),
            "the motors are read this long before each command (0: commands answer the replies "
            "to the previous one)");
    v.Field("stale_periods", stale_periods, "1", Range::Closed(1, 100),
            "commands a motor may leave unanswered before the limb stops");
    v.Field("drive_watchdog_s", drive_watchdog_s, "s", Range::LeftOpen(0, 10),
            "the motors go limp this long after their last command (AK80-9 firmware: 25 ms): a "
            "longer gap between two commands of the loop stops the limb");
    v.Field("startup_timeout_s", startup_timeout_s, "s", Range::LeftOpen(0, 10),
            "how long startup waits for every motor's reply (a protocol that replies per "
            "command)");
    v.Field("cyclic_start_timeout_s", cyclic_start_timeout_s, "s", Range::LeftOpen(0, 60),
            "how long startup waits for a drive with cyclic feedback to send its first state "
            "after its enable (one powered up late or still booting)");
    v.Field("homing_speed_rad_s", homing_speed_rad_s, "rad/s", Range::LeftOpen(0, 100),
            "speed cap of the homing move");
    v.Field("homing_gain_1_s", homing_gain_1_s, "1/s", Range::LeftOpen(0, 100),
            "homing speed per radian of error");
    v.Field("homing_tolerance_deg", homing_tolerance_deg, "deg", Range::LeftOpen(0, 10),
            "homing ends within this of the home posture");
    v.Field("homing_timeout_s", homing_timeout_s, "s", Range::LeftOpen(0, 600),
            "homing that takes longer stops the limb");
    v.Field("stop_hold_s", stop_hold_s, "s", Range::Closed(0, 1),
            "zero velocity is held this long before motor mode is exited on a stop");
    v.Field("reply_speed_margin_rad_s", reply_speed_margin_rad_s, "rad/s", Range::Closed(0, 100),
            "a reply implying a joint turned faster than velocity_limit_rad_s + this is dropped");
    v.Field("reply_jump_margin_rad", reply_jump_margin_rad, "rad", Range::Closed(0, 10),
            "slack on that bound for quantisation and timing");
    v.Field("soft_limit_tolerance_deg", soft_limit_tolerance_deg, "deg", Range::Closed(0, 30),
            "a joint measured past a soft limit by more than this stops the limb");
    v.Field("drift_window_s", drift_window_s, "s", Range::LeftOpen(0.01, 10),
            "time constant of the window over which a joint's reported angle must agree with its "
            "reported speed, integrated");
    v.Field("drift_tolerance_deg", drift_tolerance_deg, "deg", Range::Closed(0.1, 360),
            "a reported angle that moved more than this apart from the integrated reported speed "
            "within that window stops the limb (a drifting or slipping encoder)");
    v.Field("temperature_warn_c", temperature_warn_c, "°C", Range::Closed(-20, 127),
            "a motor reporting this temperature or more is warned about once");
    v.Field("temperature_limit_c", temperature_limit_c, "°C", Range::Closed(-20, 127),
            "a motor reporting this temperature or more stops the limb");
    v.Field("realtime_priority", realtime_priority, "1", Range::Closed(0, 99),
            "SCHED_FIFO priority of gaitlab real's control loop (0: the default scheduler)");
    v.Flag("motor_model_matches", motor_model_matches,
           "drive a policy trained for another protocol's drives: their motor model matches");
  }
  /// Soft limits ordered, homing no faster than the velocity limit, the warning temperature at
  /// most the limit. @throws base::RuleBroken.
  void Validate() const;
};

/// The soft limits lie inside the motors' position range (past it a reading saturates and the
/// limits could not be watched), and the speed clamp inside their speed range.
/// @throws base::RuleBroken.
void CheckRealFitsMotor(const CanLimbConfig& real, const sim2d::MotorConfig& motor);

}  // namespace hw
