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
/// Joint ↔ motor (per joint, the mounting): θ_joint = direction·p_motor/gear_ratio + zero_offset,
/// ω_joint = direction·v_motor/gear_ratio, τ_joint = direction·gear_ratio·τ_motor; gains scale by
/// 1/gear_ratio² from joint to motor.

#include <array>
#include <cstdint>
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
  }
  /// Gains within the protocol's ranges × gear_ratio², mounting directions ±1.
  /// @throws base::RuleBroken.
  void Validate() const;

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
  /// The commands that put each joint under `reference` (a controller's own p_ref, ω_ref and
  /// τ_ff, with the configured gains): p_ref bounded as Step bounds its integrated reference (the
  /// bounds, then the windup band around `q_measured_rad`), ω_ref and τ_ff as given. The reference
  /// kept is the p_ref sent, so a later Step integrates on from it.
  ImpedanceCommands Follow(const JointReference& reference, const JointVector& q_measured_rad,
                           const JointVector& p_lower_rad, const JointVector& p_upper_rad);
  const JointVector& p_ref_rad() const { return p_ref_; }

 private:
  // Joint j's position reference `p_rad` within [lower, upper] and the windup band around the
  // measured `q_rad` (with kp = 0, the measured angle within the bounds).
  double Bounded(int j, double p_rad, double q_rad, double lower_rad, double upper_rad) const;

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

/// The law of every joint evaluated implicitly at the end of a sub-step of h seconds, against the
/// mass matrix M and bias torques b of the true limb at its start, with the armature A and the
/// friction f(ω) = c·tanh(ω/ε) + β·ω linearised over the sub-step: with τ0 = kp·(p_ref − θ) +
/// kd·ω_ref + τ_ff and D = kd + h·kp, the motor torque is τm = s·sat(τ0 − D·ω⁺), and the joints
/// obey (M + A)·y = τm − f(ω⁺) − b with ω⁺ = ω + h·y. A saturated joint's torque is fixed at its
/// limit and the solve repeated (an active set, at most kNumJoints + 1 solves). Stable for any
/// gains: every term it adds to M is positive. Box2D, which knows M but not A, gets link_nm = τm −
/// A·y − f(ω⁺).
MotorTorques ImplicitMotorTorques(const ImpedanceCommands& commands, const MotorConfig& motor,
                                  const JointVector& q_rad, const JointVector& omega_rad_s,
                                  const Eigen::Matrix<double, kNumJoints, kNumJoints>& mass_kg_m2,
                                  const JointVector& bias_nm, double h_s);

/// The friction torque the joints lose at speed ω, N·m (for the reference inverse dynamics).
JointVector FrictionTorques(const MotorConfig& motor, const JointVector& omega_rad_s);

}  // namespace sim2d
