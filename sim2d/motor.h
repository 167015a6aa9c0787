#pragma once
/// The joint actuators (docs/design.md §3): three impedance-mode motors (T-Motor AK80-9 by
/// default), described once for the simulation, the motor emulator and the real limb (the
/// experiment file's `motor` section).
///
/// The firmware runs τ = kp·(p_ref − θ) + kd·(ω_ref − ω) + τ_ff at 40 kHz and saturates the sum at
/// its current limit. The host sends one command per control step (MotorController): the velocity
/// command as ω_ref, a position reference that integrates it (the law's kp then acts as integral
/// action on the speed), and the bias torque of the host's own model as τ_ff. Every command and
/// reply crosses the wire as the protocol's fixed-point fields over the motor's ranges (the plant's
/// sim2d::WireModel, sim2d/wire_model.h: the motors' protocol owns the resolutions), and acts
/// `latency_s` after the state it answers was read. A real joint also carries its rotor's reflected
/// inertia (armature) and friction.
///
/// `motor.model: odrive_cascade` puts an ODrive's cascaded loop in the firmware's law's place
/// (OdriveCascade below): the drive's own gains, limits and velocity integrator at its loop rate,
/// and the cyclic encoder estimates the host reads (sim2d/cyclic_feedback.h) instead of a reply.
///
/// Joint ↔ motor (per joint, the mounting): θ_joint = direction·p_motor/gear_ratio + zero_offset,
/// ω_joint = direction·v_motor/gear_ratio, τ_joint = direction·gear_ratio·τ_motor; gains scale by
/// 1/gear_ratio² from joint to motor.

#include <array>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Core>

#include "base/fields.h"
#include "sim2d/limb.h"

namespace sim2d {

/// The motor's fixed-point ranges, motor side (not on the wire: both ends must agree). The AK80-9's
/// by default (CubeMars AK Series Driver Manual, MIT-mode table): p ±12.5 rad, v ±50 rad/s, kp
/// 0–500 N·m/rad, kd 0–5 N·m·s/rad, τ ±18 N·m. The key bounds only catch typos.
struct MotorRanges {
  double p_min_rad{-12.5};
  double p_max_rad{12.5};
  double v_min_rad_s{-50.0};
  double v_max_rad_s{50.0};
  double kp_min{0.0};
  double kp_max{500.0};
  double kd_min{0.0};
  double kd_max{5.0};
  /// τ_ff in commands, the measured torque in replies.
  double t_min_nm{-18.0};
  double t_max_nm{18.0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("p_min_rad", p_min_rad, "rad", Range::Closed(-1000, 1000),
            "position range of the protocol, low end (motor side)");
    v.Field("p_max_rad", p_max_rad, "rad", Range::Closed(-1000, 1000), "position range, high end");
    v.Field("v_min_rad_s", v_min_rad_s, "rad/s", Range::Closed(-1000, 1000),
            "velocity range, low end");
    v.Field("v_max_rad_s", v_max_rad_s, "rad/s", Range::Closed(-1000, 1000),
            "velocity range, high end");
    v.Field("kp_min", kp_min, "N·m/rad", Range::Closed(0, 1e4), "kp range, low end");
    v.Field("kp_max", kp_max, "N·m/rad", Range::Closed(0, 1e4), "kp range, high end");
    v.Field("kd_min", kd_min, "N·m·s/rad", Range::Closed(0, 1000), "kd range, low end");
    v.Field("kd_max", kd_max, "N·m·s/rad", Range::Closed(0, 1000), "kd range, high end");
    v.Field("t_min_nm", t_min_nm, "N·m", Range::Closed(-1000, 1000), "torque range, low end");
    v.Field("t_max_nm", t_max_nm, "N·m", Range::Closed(-1000, 1000), "torque range, high end");
  }
  /// Each low end below its high end in single precision (the codec's and the firmware's
  /// arithmetic: ends equal as floats would divide by zero). @throws base::RuleBroken.
  void Validate() const;
};

/// One joint's impedance command, joint side: what a command frame carries, in the joint's terms.
struct ImpedanceCommand {
  double p_ref_rad = 0.0;        ///< position reference, rad
  double omega_ref_rad_s = 0.0;  ///< velocity reference, rad/s
  double kp_nm_per_rad = 0.0;    ///< position gain, N·m/rad, ≥ 0
  double kd_nm_s_per_rad = 0.0;  ///< velocity gain, N·m·s/rad, ≥ 0
  double tau_ff_nm = 0.0;        ///< feed-forward torque, N·m
};
using ImpedanceCommands = std::array<ImpedanceCommand, kNumJoints>;

/// One motor's mounting on its joint.
struct JointMount {
  /// +1 when the motor's positive direction is the joint's (counter-clockwise), −1 when opposite.
  int direction = 1;
  /// Motor output angle per joint angle (an external reduction after the motor's own gearbox).
  double gear_ratio = 1.0;
  /// Joint angle at which the motor reads zero, rad.
  double zero_offset_rad = 0.0;
};

/// Joint angle (rad) for a motor position (rad): direction·p/gear_ratio + zero_offset.
double JointAngleFromMotor(const JointMount& joint, double p_motor_rad);
/// Motor position (rad) for a joint angle (rad): the inverse of JointAngleFromMotor.
double MotorPositionFromJoint(const JointMount& joint, double q_rad);

/// The law each drive runs (`motor.model`).
enum class MotorLaw {
  kMitImpedance,   ///< τ = kp·(p_ref − θ) + kd·(ω_ref − ω) + τ_ff (the MIT firmware)
  kOdriveCascade,  ///< ODrive's position → velocity → torque cascade (OdriveCascade)
};

/// ODrive's controller as `motor.model: odrive_cascade` configures it, for one joint, in SI joint
/// side. The firmware's own units (odrive-interface.yaml, ODrive.Controller.Config) are at the
/// drive's encoder, motor side: with g = gear_ratio, pos_gain (turn/s)/turn = the joint's
/// (rad/s)/rad; vel_gain N·m/(turn/s) = 2π/g² × the joint's N·m·s/rad; vel_integrator_gain
/// N·m/(turn/s·s) = 2π/g² × the joint's N·m/rad; vel_limit turn/s = g/2π × the joint's rad/s;
/// vel_integrator_limit and torques N·m = the joint's N·m / g (OdriveFirmwareUnits).
struct OdriveGains {
  double pos_gain_rad_s_per_rad = 0.0;
  double vel_gain_nm_s_per_rad = 0.0;
  double vel_integrator_gain_nm_per_rad = 0.0;
  double vel_integrator_limit_nm = std::numeric_limits<double>::infinity();
  double vel_limit_rad_s = std::numeric_limits<double>::infinity();
  bool enable_vel_limit = true;
  double torque_limit_nm = 0.0;  ///< the drive's max_available_torque, joint side
  double loop_hz = 8000.0;
};

/// OdriveGains in the firmware's units at the drive (motor side, turns), what `gaitlab real` sends.
struct OdriveFirmwareGains {
  double pos_gain = 0.0;              ///< (turn/s)/turn
  double vel_gain = 0.0;              ///< N·m/(turn/s)
  double vel_integrator_gain = 0.0;   ///< N·m/(turn/s·s)
  double vel_integrator_limit = 0.0;  ///< N·m
  double vel_limit = 0.0;             ///< turn/s
};
OdriveFirmwareGains OdriveFirmwareUnits(const OdriveGains& joint_side, double gear_ratio);

/// The joint actuators: the experiment file's `motor` section. Gains and the armature are joint
/// side; the torque limit and the protocol ranges are the motor's own.
struct MotorConfig {
  std::string name{"AK80-9"};
  std::array<int, kNumJoints> direction{1, 1, 1};
  std::array<double, kNumJoints> gear_ratio{1.0, 1.0, 1.0};
  std::array<double, kNumJoints> zero_offset_rad{0.0, 0.0, 0.0};
  /// The law's position gain: with the host integrating p_ref it is integral action on the joint's
  /// speed, so a misjudged payload or friction leaves no steady speed error. kd ≤ 5 bounds it: at
  /// these values the slowest coupled mode keeps a damping ratio ≥ 0.62 from 0 to 7 kg
  /// (docs/design.md §3).
  std::array<double, kNumJoints> kp_nm_per_rad{10.0, 20.0, 60.0};
  /// At the AK80-9's kd ceiling on the hip and the knee, which carry 0.5–1.1 kg·m² with a payload.
  std::array<double, kNumJoints> kd_nm_s_per_rad{5.0, 5.0, 4.0};
  /// The controller model's gravity, Coriolis and load torque as τ_ff (the model's payload is
  /// load.model_mass_kg).
  bool bias_feedforward{true};
  /// A blocked joint does not wind its reference up without bound.
  double windup_limit_factor{1.0};
  /// The firmware's current limit as a torque at the motor's output: the law's whole sum saturates
  /// there (AK80-9 peak torque, maker's data sheet).
  double torque_limit_nm{18.0};
  /// True torque per commanded torque: a torque-constant error (a bench identification found 0.86
  /// on one AK80-9, neurobionics/TMotorCANControl). Randomised in training, 1 by default.
  double torque_scale{1.0};
  /// A command acts this long after the state it answers was read: the real loop reads the motors
  /// one poll lead before each command (real.poll_lead_s, 1.5 ms) and the frames take ~0.3 ms.
  double latency_s{0.002};
  /// The rotor's inertia reflected at the joint, I_rotor·(9·gear_ratio)²: 6.07e-5 kg·m² × 81
  /// (CubeMars rotor inertia of the AK80 series). 11 times the unloaded foot's own inertia.
  std::array<double, kNumJoints> armature_kg_m2{4.92e-3, 4.92e-3, 4.92e-3};
  /// Coulomb friction at the joint (0.27 N·m unloaded, identified on an AK80-9 by
  /// neurobionics/TMotorCANControl), smoothed as c·tanh(ω / friction_smoothing_rad_s).
  std::array<double, kNumJoints> coulomb_friction_nm{0.27, 0.27, 0.27};
  /// Viscous friction (0–0.08 identified on AK80-6 units, dfki-ric double_pendulum).
  std::array<double, kNumJoints> viscous_friction_nm_s_per_rad{0.02, 0.02, 0.02};
  double friction_smoothing_rad_s{0.02};
  /// Every command and reply through the protocol's bits, as on the wire: the policy sees the
  /// 0.024 rad/s speed steps the real limb reports.
  bool quantize{true};
  /// Motor side.
  MotorRanges ranges;

  /// `mit_impedance` (the default) or `odrive_cascade`: what each drive does with a command. Under
  /// odrive_cascade a command's p_ref, ω_ref and τ_ff are Set_Input_Pos's Input_Pos, Vel_FF and
  /// Torque_FF (INPUT_MODE_PASSTHROUGH, CONTROL_MODE_POSITION_CONTROL), its kp and kd are ignored,
  /// and the drive runs the odrive_* gains below (sent once at enable); torque_limit_nm is the
  /// drive's max_available_torque (min(current_lim × torque_constant, torque_lim)).
  std::string model{"mit_impedance"};
  // ODrive's defaults, firmware v0.5.6 (github.com/odriverobotics/ODrive at f9b5419c,
  // Firmware/MotorControl/controller.hpp:27-33 and :45), in SI at the joint for gear_ratio 1 (the
  // conversion: OdriveGains). A limb that carries a payload needs its own (docs/design.md §3).
  /// pos_gain = 20 (turn/s)/turn.
  std::array<double, kNumJoints> odrive_pos_gain_rad_s_per_rad{20.0, 20.0, 20.0};
  /// vel_gain = 1/6 N·m/(turn/s) = 1/(12π) N·m·s/rad.
  std::array<double, kNumJoints> odrive_vel_gain_nm_s_per_rad{1.0 / (12.0 * std::numbers::pi),
                                                              1.0 / (12.0 * std::numbers::pi),
                                                              1.0 / (12.0 * std::numbers::pi)};
  /// vel_integrator_gain = 2/6 N·m/(turn/s·s) = 1/(6π) N·m/rad.
  std::array<double, kNumJoints> odrive_vel_integrator_gain_nm_per_rad{
      1.0 / (6.0 * std::numbers::pi), 1.0 / (6.0 * std::numbers::pi),
      1.0 / (6.0 * std::numbers::pi)};
  /// vel_integrator_limit = infinity (no limit).
  std::array<double, kNumJoints> odrive_vel_integrator_limit_nm{
      std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::infinity()};
  /// vel_limit = 2 turn/s = 4π rad/s, enable_vel_limit = true.
  std::array<double, kNumJoints> odrive_vel_limit_rad_s{
      4.0 * std::numbers::pi, 4.0 * std::numbers::pi, 4.0 * std::numbers::pi};
  bool odrive_enable_vel_limit{true};
  /// The control loop runs at the current measurement's rate: 168 MHz / (2 × 3500 × 3) = 8 kHz
  /// (Firmware/Board/v3/Inc/main.h:69-75, board.h:117).
  double odrive_loop_hz{8000.0};
  /// Encoder_Estimates is cyclic, every encoder_rate_ms = 10 ms (Firmware/MotorControl/axis.hpp:58;
  /// encoder_msg_rate_ms on ODrive S1/Pro, also 10 ms).
  double odrive_feedback_period_s{0.01};
  /// From the drive's sample to the host holding it: the 8-byte frame at 1 Mbit/s (~0.13 ms) and
  /// the host's socket; an estimate, not a measurement.
  double odrive_feedback_latency_s{0.0005};
  /// When the first estimate after a reset is sampled: the drive's clock is not the host's, and a
  /// drifting one leaves the held estimate latency + period/2 old on average, the default's age.
  double odrive_feedback_phase_s{0.005};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Text("name", name, "motor model (for logs)");
    v.Field("direction", direction, "", Range::Closed(-1, 1),
            "+1: the motor turns its joint counter-clockwise; −1: clockwise");
    v.Field("gear_ratio", gear_ratio, "1", Range::Closed(0.01, 1000),
            "motor output angle per joint angle (a reduction after the motor's own gearbox)");
    v.Field("zero_offset_rad", zero_offset_rad, "rad", Range::Closed(-6.2832, 6.2832),
            "joint angle at which each motor reads zero");
    v.Field("kp_nm_per_rad", kp_nm_per_rad, "N·m/rad", Range::Closed(0, 1e6),
            "position gain of the MIT law, joint side (integral action on the speed)");
    v.Field("kd_nm_s_per_rad", kd_nm_s_per_rad, "N·m·s/rad", Range::LeftOpen(0, 1e6),
            "velocity gain of the MIT law, joint side");
    v.Flag("bias_feedforward", bias_feedforward,
           "send the controller model's gravity, Coriolis and load torque as τ_ff");
    v.Field("windup_limit_factor", windup_limit_factor, "1", Range::Closed(1, 100),
            "largest position-reference lead, in units of the joint's torque limit / kp");
    v.Field("torque_limit_nm", torque_limit_nm, "N·m", Range::LeftOpen(0, 1000),
            "peak torque at the motor's output: the law's sum saturates there");
    v.Field("torque_scale", torque_scale, "1", Range::Closed(0.1, 10),
            "true torque per commanded torque (a torque-constant error)");
    v.Field("latency_s", latency_s, "s", Range::Closed(0, 0.1),
            "a command acts this long after the state it answers was read (sim)");
    v.Field("armature_kg_m2", armature_kg_m2, "kg·m²", Range::Closed(0, 10),
            "rotor inertia reflected at each joint");
    v.Field("coulomb_friction_nm", coulomb_friction_nm, "N·m", Range::Closed(0, 100),
            "Coulomb friction at each joint");
    v.Field("viscous_friction_nm_s_per_rad", viscous_friction_nm_s_per_rad, "N·m·s/rad",
            Range::Closed(0, 100), "viscous friction at each joint");
    v.Field("friction_smoothing_rad_s", friction_smoothing_rad_s, "rad/s", Range::LeftOpen(0, 1),
            "speed over which Coulomb friction builds up (c·tanh(ω/ε))");
    v.Flag("quantize", quantize, "every command and reply through the protocol's bits (sim)");
    v.Inline(ranges);
    v.Choice("model", model, {"mit_impedance", "odrive_cascade"},
             "the drive's law: the MIT impedance (kp, kd) or ODrive's position/velocity cascade "
             "(the odrive_* keys; a command's kp and kd ignored)");
    v.Field("odrive_pos_gain_rad_s_per_rad", odrive_pos_gain_rad_s_per_rad, "1/s",
            Range::Closed(0, 1e4),
            "ODrive pos_gain, joint side ((turn/s)/turn at the drive; firmware default 20)");
    v.Field("odrive_vel_gain_nm_s_per_rad", odrive_vel_gain_nm_s_per_rad, "N·m·s/rad",
            Range::Closed(0, 1e4),
            "ODrive vel_gain, joint side (× 2π/gear_ratio² = N·m/(turn/s) at the drive; "
            "firmware default 1/6 N·m/(turn/s))");
    v.Field("odrive_vel_integrator_gain_nm_per_rad", odrive_vel_integrator_gain_nm_per_rad,
            "N·m/rad", Range::Closed(0, 1e6),
            "ODrive vel_integrator_gain, joint side (× 2π/gear_ratio² = N·m/(turn/s·s) at the "
            "drive; firmware default 1/3)");
    v.Field("odrive_vel_integrator_limit_nm", odrive_vel_integrator_limit_nm, "N·m",
            Range::Closed(0, std::numeric_limits<double>::infinity()),
            "ODrive vel_integrator_limit, joint side (inf: none, the firmware default)");
    v.Field("odrive_vel_limit_rad_s", odrive_vel_limit_rad_s, "rad/s", Range::LeftOpen(0, 1e4),
            "ODrive vel_limit, joint side (× gear_ratio/2π = turn/s at the drive; firmware "
            "default 2 turn/s)");
    v.Flag("odrive_enable_vel_limit", odrive_enable_vel_limit,
           "ODrive enable_vel_limit: clamp Vel_FF and the velocity setpoint to the vel_limit");
    v.Field("odrive_loop_hz", odrive_loop_hz, "Hz", Range::Closed(100, 1e5),
            "rate of the drive's control loop (ODrive v3: 8 kHz)");
    v.Field("odrive_feedback_period_s", odrive_feedback_period_s, "s", Range::LeftOpen(0, 1),
            "period of the cyclic Encoder_Estimates (encoder_rate_ms, firmware default 10 ms)");
    v.Field("odrive_feedback_latency_s", odrive_feedback_latency_s, "s", Range::Closed(0, 0.1),
            "from an estimate's sample to the host holding it (sim)");
    v.Field("odrive_feedback_phase_s", odrive_feedback_phase_s, "s", Range::LeftOpen(0, 1),
            "when the first estimate after a reset is sampled, at most the period (sim)");
  }
  /// Gains within the protocol's ranges × gear_ratio², mounting directions ±1, the feedback's phase
  /// within its period. @throws base::RuleBroken.
  void Validate() const;

  MotorLaw law() const {
    return model == "odrive_cascade" ? MotorLaw::kOdriveCascade : MotorLaw::kMitImpedance;
  }
  /// `joint`'s ODrive controller, joint side.
  OdriveGains odrive(int joint) const;
  /// The drive's stiffness against a position error at `joint`, N·m/rad: kp, or under the cascade
  /// vel_gain × pos_gain (what bounds the host's reference lead).
  double position_stiffness_nm_per_rad(int joint) const;

  JointMount mount(int joint) const {
    return {direction[joint], gear_ratio[joint], zero_offset_rad[joint]};
  }
  /// The torque limit at `joint`, joint side (gear_ratio × torque_limit_nm), N·m.
  double joint_torque_limit_nm(int joint) const { return gear_ratio[joint] * torque_limit_nm; }
};

/// The host's velocity law (SimLimb and CanLimb alike), once per control step: the position
/// reference integrates the speed command within the windup band around the measured angle (and,
/// on the real limb, within its soft limits), ω_ref is the command, τ_ff the bias torque given.
class MotorController {
 public:
  MotorController(const MotorConfig& config, double control_period_s);
  /// The reference starts at `q_rad` (a hold).
  void Reset(const JointVector& q_rad);
  /// One joint's reference starts at `q_rad`.
  void ResetJoint(int joint, double q_rad) { p_ref_[joint] = q_rad; }
  /// The commands for one control step. `bias_nm` is the controller model's bias torque at the
  /// measured state (used when config.bias_feedforward); `p_lower`/`p_upper` bound the reference.
  ImpedanceCommands Step(const JointVector& omega_cmd_rad_s, const JointVector& q_measured_rad,
                         const JointVector& bias_nm, const JointVector& p_lower_rad,
                         const JointVector& p_upper_rad);
  const JointVector& p_ref_rad() const { return p_ref_; }

 private:
  MotorConfig config_;
  double period_s_;
  JointVector p_ref_ = JointVector::Zero();
};

/// What the motors do to the limb over one sub-step.
struct MotorTorques {
  JointVector motor_nm;      ///< the torque each motor produces (the law, saturated, scaled), N·m
  JointVector link_nm;       ///< what reaches the links: motor_nm less the rotor's and friction's
  JointVector accel_rad_s2;  ///< the joints' acceleration over the sub-step the solve predicts
};

/// One joint's law over a sub-step as the implicit solve takes it: before saturation, the motor
/// commands τ = tau0 − damping·ω⁺, ω⁺ the joint's speed at the sub-step's end.
struct LinearLaw {
  double tau0_nm = 0.0;
  double damping_nm_s_per_rad = 0.0;
};
using LinearLaws = std::array<LinearLaw, kNumJoints>;

/// The MIT law over a sub-step of h seconds at angle θ: tau0 = kp·(p_ref − θ) + kd·ω_ref + τ_ff,
/// damping = kd + h·kp (θ⁺ = θ + h·ω⁺).
LinearLaw MitLaw(const ImpedanceCommand& command, double q_rad, double h_s);

/// ODrive's controller at one tick, as Controller::update runs it in INPUT_MODE_PASSTHROUGH and
/// CONTROL_MODE_POSITION_CONTROL (Firmware/MotorControl/controller.cpp at f9b5419c):
///   input_vel and input_torque clamped to ±vel_limit (if enabled) and ±Tlim (:285-290);
///   vel_des = pos_gain·(input_pos − pos_estimate) + input_vel, clamped to ±vel_limit (:317,
///   :326-329); torque = input_torque + vel_gain·(vel_des − vel_estimate) + vel_integrator (:359,
///   :380-384); limited when the torque exceeds ±Tlim, where it is clamped (:396-405); the
///   integrator then decays by 0.99 per tick if limited, else gains vel_integrator_gain·dt·v_err,
///   and is clamped to ±vel_integrator_limit (:407-420).
/// `dt_s` may span several ticks of 1/loop_hz (a plant's sub-step): the decay is 0.99 per tick.
/// Gain scheduling, anticogging and the overspeed error are off here (their defaults, but the
/// last); limitVel's torque clamp (:137-141, :387-394) acts in torque control only.
struct CascadeTick {
  double torque_nm = 0.0;          ///< what the drive commands, saturated
  double vel_integrator_nm = 0.0;  ///< the integrator after the tick
  bool limited = false;            ///< the torque hit ±Tlim
};
CascadeTick OdriveCascade(const OdriveGains& gains, const ImpedanceCommand& input, double pos_rad,
                          double vel_rad_s, double vel_integrator_nm, double dt_s);

/// The cascade over a sub-step of h seconds from angle θ, as the implicit solve takes it: linear in
/// ω⁺ (θ⁺ = θ + h·ω⁺) where the velocity setpoint is within its limit at θ, else with that setpoint
/// at the limit. At the sub-step's end it gives OdriveCascade's unsaturated torque.
LinearLaw OdriveCascadeLaw(const OdriveGains& gains, const ImpedanceCommand& input, double q_rad,
                           double vel_integrator_nm, double h_s);

/// Every joint's law evaluated implicitly at the end of a sub-step of h seconds, against the mass
/// matrix M and bias torques b of the true limb at its start, with the armature A and the friction
/// f(ω) = c·tanh(ω/ε) + β·ω linearised over the sub-step: the motor torque is τm = s·sat(τ0 −
/// D·ω⁺), and the joints obey (M + A)·y = τm − f(ω⁺) − b with ω⁺ = ω + h·y. A saturated joint's
/// torque is fixed at its limit and the solve repeated (an active set, at most kNumJoints + 1
/// solves). Stable for any gains: every term it adds to M is positive. Box2D, which knows M but
/// not A, gets link_nm = τm − A·y − f(ω⁺).
MotorTorques ImplicitMotorTorques(const LinearLaws& laws, const MotorConfig& motor,
                                  const JointVector& omega_rad_s,
                                  const Eigen::Matrix<double, kNumJoints, kNumJoints>& mass_kg_m2,
                                  const JointVector& bias_nm, double h_s);
/// The MIT law of every joint (MitLaw) so evaluated.
MotorTorques ImplicitMotorTorques(const ImpedanceCommands& commands, const MotorConfig& motor,
                                  const JointVector& q_rad, const JointVector& omega_rad_s,
                                  const Eigen::Matrix<double, kNumJoints, kNumJoints>& mass_kg_m2,
                                  const JointVector& bias_nm, double h_s);

/// The three drives as a plant steps them: the law motor.model names, evaluated implicitly over
/// each sub-step, and what a drive keeps between sub-steps (ODrive's velocity integrator; the MIT
/// law keeps nothing). The cascade runs at the sub-step, its integrator advanced over the
/// sub-step's h·loop_hz ticks (OdriveCascade at the sub-step's end state); with sim.substeps =
/// control_period_s × odrive_loop_hz the sub-step is the drive's tick (docs/design.md §3).
class MotorDrives {
 public:
  /// The integrators at 0, as the firmware's Controller::reset leaves them at closed loop's start.
  void Reset() { vel_integrator_nm_.setZero(); }
  /// The motors' torques over one sub-step under `commands`, and the drives' state past it.
  MotorTorques SubStep(const ImpedanceCommands& commands, const MotorConfig& motor,
                       const JointVector& q_rad, const JointVector& omega_rad_s,
                       const Eigen::Matrix<double, kNumJoints, kNumJoints>& mass_kg_m2,
                       const JointVector& bias_nm, double h_s);
  const JointVector& vel_integrator_nm() const { return vel_integrator_nm_; }

 private:
  JointVector vel_integrator_nm_ = JointVector::Zero();
};

/// The friction torque the joints lose at speed ω, N·m (for the reference inverse dynamics).
JointVector FrictionTorques(const MotorConfig& motor, const JointVector& omega_rad_s);

}  // namespace sim2d
