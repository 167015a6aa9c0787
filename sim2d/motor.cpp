#include "sim2d/motor.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>

#include "base/format.h"

namespace sim2d {

void MotorRanges::Validate() const {
  auto below = [](const double& lo, const double& hi) {
    base::Require(static_cast<float>(lo) < static_cast<float>(hi), lo,
                  "below {} in single precision", hi);
  };
  below(p_min_rad, p_max_rad);
  below(v_min_rad_s, v_max_rad_s);
  below(kp_min, kp_max);
  below(kd_min, kd_max);
  below(t_min_nm, t_max_nm);
}

double JointAngleFromMotor(const JointMount& j, double p_motor_rad) {
  return j.direction * p_motor_rad / j.gear_ratio + j.zero_offset_rad;
}

double MotorPositionFromJoint(const JointMount& j, double q_rad) {
  return j.direction * j.gear_ratio * (q_rad - j.zero_offset_rad);
}

OdriveFirmwareGains OdriveFirmwareUnits(const OdriveGains& g, double gear_ratio) {
  // Per turn at the drive: a joint radian is gear_ratio / 2π turns; a joint N·m is 1/gear_ratio.
  const double turn_per_joint_rad = gear_ratio / (2.0 * std::numbers::pi);
  const double gain_scale = 1.0 / (gear_ratio * turn_per_joint_rad);
  return {g.pos_gain_rad_s_per_rad, g.vel_gain_nm_s_per_rad * gain_scale,
          g.vel_integrator_gain_nm_per_rad * gain_scale, g.vel_integrator_limit_nm / gear_ratio,
          g.vel_limit_rad_s * turn_per_joint_rad};
}

OdriveGains MotorConfig::odrive(int joint) const {
  return {odrive_pos_gain_rad_s_per_rad[joint],
          odrive_vel_gain_nm_s_per_rad[joint],
          odrive_vel_integrator_gain_nm_per_rad[joint],
          odrive_vel_integrator_limit_nm[joint],
          odrive_vel_limit_rad_s[joint],
          odrive_enable_vel_limit,
          joint_torque_limit_nm(joint),
          odrive_loop_hz};
}

double MotorConfig::position_stiffness_nm_per_rad(int joint) const {
  return law() == MotorLaw::kOdriveCascade
             ? odrive_vel_gain_nm_s_per_rad[joint] * odrive_pos_gain_rad_s_per_rad[joint]
             : kp_nm_per_rad[joint];
}

void MotorConfig::Validate() const {
  base::Require(odrive_feedback_phase_s <= odrive_feedback_period_s, odrive_feedback_phase_s,
                "at most motor.odrive_feedback_period_s ({})", odrive_feedback_period_s);
  for (int i = 0; i < kNumJoints; ++i) {
    base::Require(direction[i] == 1 || direction[i] == -1, direction[i], "+1 or -1");
    const double g2 = gear_ratio[i] * gear_ratio[i];
    auto within = [&](const double& gain, const double& lo, const double& hi, const char* unit) {
      base::Require(gain >= lo * g2 && gain <= hi * g2, gain,
                    "within [" + base::FormatNumber(lo * g2) + ", " + base::FormatNumber(hi * g2) +
                        "] " + unit + " (the protocol's range {}..{} × gear_ratio²)",
                    lo, hi);
    };
    within(kp_nm_per_rad[i], ranges.kp_min, ranges.kp_max, "N·m/rad");
    within(kd_nm_s_per_rad[i], ranges.kd_min, ranges.kd_max, "N·m·s/rad");
  }
}

MotorController::MotorController(const MotorConfig& config, double control_period_s)
    : config_(config), period_s_(control_period_s) {}

void MotorController::Reset(const JointVector& q_rad) {
  p_ref_ = q_rad;
}

double MotorController::Bounded(int j, double p_rad, double q_rad, double lower_rad,
                                double upper_rad) const {
  const double stiffness = config_.position_stiffness_nm_per_rad(j);
  // The reference is bounded before the windup band, so a joint pushed past a bound by more than
  // the band gets a reference within the band, not at the bound.
  if (stiffness > 0) {
    const double windup =
        config_.windup_limit_factor * config_.joint_torque_limit_nm(j) / stiffness;
    return std::clamp(std::clamp(p_rad, lower_rad, upper_rad), q_rad - windup, q_rad + windup);
  }
  // No position term: the reference just follows the joint (within the bounds).
  return std::clamp(q_rad, lower_rad, upper_rad);
}

ImpedanceCommands MotorController::Step(const JointVector& omega_cmd_rad_s,
                                        const JointVector& q_measured_rad,
                                        const JointVector& bias_nm, const JointVector& p_lower_rad,
                                        const JointVector& p_upper_rad) {
  ImpedanceCommands commands;
  for (int j = 0; j < kNumJoints; ++j) {
    p_ref_[j] = Bounded(j, p_ref_[j] + period_s_ * omega_cmd_rad_s[j], q_measured_rad[j],
                        p_lower_rad[j], p_upper_rad[j]);
    commands[j] = {p_ref_[j], omega_cmd_rad_s[j], config_.kp_nm_per_rad[j],
                   config_.kd_nm_s_per_rad[j], config_.bias_feedforward ? bias_nm[j] : 0.0};
  }
  return commands;
}

ImpedanceCommands MotorController::Follow(const JointReference& reference,
                                          const JointVector& q_measured_rad,
                                          const JointVector& p_lower_rad,
                                          const JointVector& p_upper_rad) {
  ImpedanceCommands commands;
  for (int j = 0; j < kNumJoints; ++j) {
    p_ref_[j] = Bounded(j, reference.q_rad[j], q_measured_rad[j], p_lower_rad[j], p_upper_rad[j]);
    commands[j] = {p_ref_[j], reference.omega_rad_s[j], config_.kp_nm_per_rad[j],
                   config_.kd_nm_s_per_rad[j], reference.tau_ff_nm[j]};
  }
  return commands;
}

JointVector FrictionTorques(const MotorConfig& motor, const JointVector& omega_rad_s) {
  JointVector f;
  for (int j = 0; j < kNumJoints; ++j) {
    f[j] =
        motor.coulomb_friction_nm[j] * std::tanh(omega_rad_s[j] / motor.friction_smoothing_rad_s) +
        motor.viscous_friction_nm_s_per_rad[j] * omega_rad_s[j];
  }
  return f;
}

LinearLaw MitLaw(const ImpedanceCommand& c, double q_rad, double h_s) {
  return {
      c.kp_nm_per_rad * (c.p_ref_rad - q_rad) + c.kd_nm_s_per_rad * c.omega_ref_rad_s + c.tau_ff_nm,
      c.kd_nm_s_per_rad + h_s * c.kp_nm_per_rad};
}

namespace {

// Controller::update's decay of a limited integrator, per tick (controller.cpp:414, a constant
// there: "TODO make decayfactor configurable").
constexpr double kLimitedIntegratorDecayPerTick = 0.99;

// The setpoints the firmware takes from its inputs in passthrough (controller.cpp:187-190), clamped
// before use (:285-290).
double VelocitySetpoint(const OdriveGains& g, const ImpedanceCommand& input) {
  return g.enable_vel_limit
             ? std::clamp(input.omega_ref_rad_s, -g.vel_limit_rad_s, g.vel_limit_rad_s)
             : input.omega_ref_rad_s;
}
double TorqueSetpoint(const OdriveGains& g, const ImpedanceCommand& input) {
  return std::clamp(input.tau_ff_nm, -g.torque_limit_nm, g.torque_limit_nm);
}

}  // namespace

CascadeTick OdriveCascade(const OdriveGains& g, const ImpedanceCommand& input, double pos_rad,
                          double vel_rad_s, double vel_integrator_nm, double dt_s) {
  double vel_des =
      VelocitySetpoint(g, input) + g.pos_gain_rad_s_per_rad * (input.p_ref_rad - pos_rad);
  if (g.enable_vel_limit) vel_des = std::clamp(vel_des, -g.vel_limit_rad_s, g.vel_limit_rad_s);
  const double v_err = vel_des - vel_rad_s;
  const double torque =
      TorqueSetpoint(g, input) + g.vel_gain_nm_s_per_rad * v_err + vel_integrator_nm;
  CascadeTick tick;
  tick.limited = std::abs(torque) > g.torque_limit_nm;
  tick.torque_nm = std::clamp(torque, -g.torque_limit_nm, g.torque_limit_nm);
  const double integrator =
      tick.limited ? vel_integrator_nm * std::pow(kLimitedIntegratorDecayPerTick, dt_s * g.loop_hz)
                   : vel_integrator_nm + g.vel_integrator_gain_nm_per_rad * dt_s * v_err;
  tick.vel_integrator_nm =
      std::clamp(integrator, -g.vel_integrator_limit_nm, g.vel_integrator_limit_nm);
  return tick;
}

LinearLaw OdriveCascadeLaw(const OdriveGains& g, const ImpedanceCommand& input, double q_rad,
                           double vel_integrator_nm, double h_s) {
  const double base = TorqueSetpoint(g, input) + vel_integrator_nm;
  const double vel_des =
      VelocitySetpoint(g, input) + g.pos_gain_rad_s_per_rad * (input.p_ref_rad - q_rad);
  if (g.enable_vel_limit && std::abs(vel_des) > g.vel_limit_rad_s) {
    // The setpoint sits at its limit over the sub-step: only the velocity term acts on ω⁺.
    return {base + g.vel_gain_nm_s_per_rad * std::copysign(g.vel_limit_rad_s, vel_des),
            g.vel_gain_nm_s_per_rad};
  }
  // vel_gain·(vel_des(θ⁺) − ω⁺) with θ⁺ = θ + h·ω⁺.
  return {base + g.vel_gain_nm_s_per_rad * vel_des,
          g.vel_gain_nm_s_per_rad * (1.0 + h_s * g.pos_gain_rad_s_per_rad)};
}

MotorTorques ImplicitMotorTorques(const ImpedanceCommands& commands, const MotorConfig& motor,
                                  const JointVector& q_rad, const JointVector& omega_rad_s,
                                  const Eigen::Matrix<double, kNumJoints, kNumJoints>& mass_kg_m2,
                                  const JointVector& bias_nm, double h_s) {
  LinearLaws laws;
  for (int j = 0; j < kNumJoints; ++j) laws[j] = MitLaw(commands[j], q_rad[j], h_s);
  return ImplicitMotorTorques(laws, motor, omega_rad_s, mass_kg_m2, bias_nm, h_s);
}

MotorTorques MotorDrives::SubStep(const ImpedanceCommands& commands, const MotorConfig& motor,
                                  const JointVector& q_rad, const JointVector& omega_rad_s,
                                  const Eigen::Matrix<double, kNumJoints, kNumJoints>& mass_kg_m2,
                                  const JointVector& bias_nm, double h_s) {
  if (motor.law() == MotorLaw::kMitImpedance) {
    return ImplicitMotorTorques(commands, motor, q_rad, omega_rad_s, mass_kg_m2, bias_nm, h_s);
  }
  std::array<OdriveGains, kNumJoints> gains;
  LinearLaws laws;
  for (int j = 0; j < kNumJoints; ++j) {
    gains[j] = motor.odrive(j);
    laws[j] = OdriveCascadeLaw(gains[j], commands[j], q_rad[j], vel_integrator_nm_[j], h_s);
  }
  const MotorTorques out = ImplicitMotorTorques(laws, motor, omega_rad_s, mass_kg_m2, bias_nm, h_s);
  // The integrator over the sub-step's ticks, from the drive's estimate at its end.
  for (int j = 0; j < kNumJoints; ++j) {
    const double omega_end = omega_rad_s[j] + h_s * out.accel_rad_s2[j];
    vel_integrator_nm_[j] = OdriveCascade(gains[j], commands[j], q_rad[j] + h_s * omega_end,
                                          omega_end, vel_integrator_nm_[j], h_s)
                                .vel_integrator_nm;
  }
  return out;
}

MotorTorques ImplicitMotorTorques(const LinearLaws& laws, const MotorConfig& motor,
                                  const JointVector& omega_rad_s,
                                  const Eigen::Matrix<double, kNumJoints, kNumJoints>& mass_kg_m2,
                                  const JointVector& bias_nm, double h_s) {
  const double s = motor.torque_scale;
  const double eps = motor.friction_smoothing_rad_s;
  JointVector tau0, damping, friction, friction_slope, limit;
  for (int j = 0; j < kNumJoints; ++j) {
    tau0[j] = laws[j].tau0_nm;
    damping[j] = laws[j].damping_nm_s_per_rad;
    const double t = std::tanh(omega_rad_s[j] / eps);
    const double coulomb = motor.coulomb_friction_nm[j];
    const double viscous = motor.viscous_friction_nm_s_per_rad[j];
    friction[j] = coulomb * t + viscous * omega_rad_s[j];
    // d f / d ω, ≥ 0: the friction is linearised over the sub-step like the damper.
    friction_slope[j] = viscous + coulomb / eps * (1.0 - t * t);
    limit[j] = motor.joint_torque_limit_nm(j);
  }
  // Active set: 0 for a joint under its law, ±1 for one saturated at ±limit. Joints only join it,
  // so the loop ends after at most kNumJoints + 1 solves.
  std::array<int, kNumJoints> saturated{};
  JointVector accel = JointVector::Zero();
  for (int pass = 0; pass <= kNumJoints; ++pass) {
    Eigen::Matrix<double, kNumJoints, kNumJoints> lhs = mass_kg_m2;
    JointVector rhs = -friction - bias_nm;
    for (int j = 0; j < kNumJoints; ++j) {
      lhs(j, j) += motor.armature_kg_m2[j] + h_s * friction_slope[j];
      if (saturated[j] == 0) {
        lhs(j, j) += h_s * s * damping[j];
        rhs[j] += s * (tau0[j] - damping[j] * omega_rad_s[j]);
      } else {
        rhs[j] += s * saturated[j] * limit[j];
      }
    }
    accel = lhs.llt().solve(rhs);
    bool changed = false;
    for (int j = 0; j < kNumJoints; ++j) {
      if (saturated[j] != 0) continue;
      const double commanded = tau0[j] - damping[j] * (omega_rad_s[j] + h_s * accel[j]);
      if (std::abs(commanded) > limit[j]) {
        saturated[j] = commanded > 0 ? 1 : -1;
        changed = true;
      }
    }
    if (!changed) break;
  }
  MotorTorques out;
  for (int j = 0; j < kNumJoints; ++j) {
    const double commanded = saturated[j] != 0
                                 ? saturated[j] * limit[j]
                                 : tau0[j] - damping[j] * (omega_rad_s[j] + h_s * accel[j]);
    out.motor_nm[j] = s * commanded;
    out.link_nm[j] = out.motor_nm[j] - motor.armature_kg_m2[j] * accel[j] - friction[j] -
                     h_s * friction_slope[j] * accel[j];
  }
  out.accel_rad_s2 = accel;
  return out;
}

}  // namespace sim2d
