#pragma once
/// The second Plant, which proves the seam (STYLE item 12): not Box2D but the limb's joint-space
/// equations of motion (sim2d::LimbDynamics, the reference the Box2D plant is checked against)
/// under the same motor model, integrated by semi-implicit Euler with the implicit law's
/// acceleration. No contacts and no terrain: the joints stop at their limits, and that is the only
/// interference besides a NaN. Everything it needs is engine-neutral sim2d (the motor law, the
/// host's controller, the wire model it is given, the configs): a new engine needs no more from
/// sim2d than this.

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <utility>

#include "base/demand.h"
#include "base/fields.h"
#include "sim2d/cyclic_feedback.h"
#include "sim2d/dynamics.h"
#include "sim2d/kinematics.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"
#include "sim2d/plant.h"
#include "sim2d/sim_config.h"
#include "sim2d/wire_model.h"

namespace sim2d::testing {

class JointPlant final : public Plant {
 public:
  JointPlant(const SimConfig& sim, const LimbConfig& limb, const LoadConfig& load,
             const TerrainConfig& terrain, const MotorConfig& motor,
             std::shared_ptr<const WireModel> wire, const SensorConfig& sensor = {})
      : sim_(sim),
        limb_(limb),
        load_(load),
        terrain_(terrain),
        motor_(motor),
        wire_(PlantWire(motor, std::move(wire))),
        sensor_(sensor),
        plant_motor_(motor),
        dynamics_(limb, load, terrain.gravity_m_s2),
        model_(limb, load.Modelled(), terrain.gravity_m_s2),
        controller_(motor, sim.control_period_s),
        feedback_(motor) {
    base::Check(sim, "sim");
    base::Check(limb, "limb");
    base::Check(load, "load");
    base::Check(motor, "motor");
    base::Check(sensor, "sensor");
    for (int i = 0; i < kNumJoints; ++i) {
      lower_rad_[i] = limb.joint_lower_deg[i] * kDeg;
      upper_rad_[i] = limb.joint_upper_deg[i] * kDeg;
    }
    ApplyVariation();
    Pose(0.5 * (lower_rad_ + upper_rad_));
  }

  void Reset(const JointVector& q_home_rad) override {
    for (int i = 0; i < kNumJoints; ++i) {
      if (!std::isfinite(q_home_rad[i]) || q_home_rad[i] < lower_rad_[i] ||
          q_home_rad[i] > upper_rad_[i]) {
        throw std::runtime_error("JointPlant::Reset: q_home outside the joint limits");
      }
    }
    ApplyVariation();
    Pose(q_home_rad);
    impedance_mode_.fill(false);
    omega_cmd_.setZero();
    reference_.reset();
    controller_.Reset(q_home_rad);
    drives_.Reset();
    feedback_.Restart(state_.q_rad, state_.omega_rad_s);
    queue_.clear();
    active_ = HostCommands(JointVector::Zero());
    for (int k = 0; k < sim_.settle_steps; ++k) Advance();
    state_.t_s = 0.0;
    if (cyclic_feedback()) {
      feedback_.Restart(state_.q_rad, state_.omega_rad_s);
      Measure();
    }
  }
  void Command(const JointVector& omega_cmd_rad_s) override {
    const double limit = limb_.velocity_limit_rad_s;
    for (int i = 0; i < kNumJoints; ++i) {
      if (impedance_mode_[i] || reference_) controller_.ResetJoint(i, state_.measured.q_rad[i]);
      impedance_mode_[i] = false;
      const double w = std::isfinite(omega_cmd_rad_s[i]) ? omega_cmd_rad_s[i] : 0.0;
      omega_cmd_[i] = std::clamp(w, -limit, limit);
    }
    reference_.reset();
  }
  void CommandReference(const JointReference& reference) override {
    const double limit = limb_.velocity_limit_rad_s;
    impedance_mode_.fill(false);
    reference_ = reference;
    reference_->omega_rad_s = reference.omega_rad_s.cwiseMax(-limit).cwiseMin(limit);
  }
  void Advance() override {
    if (std::count(impedance_mode_.begin(), impedance_mode_.end(), true) < kNumJoints) {
      queue_.push_back({state_.t_s + plant_motor_.latency_s, HostCommands(omega_cmd_)});
    }
    const int n = sim_.substeps;
    const double h = sim_.control_period_s / n;
    JointVector q = state_.q_rad, omega = state_.omega_rad_s, tau_sum = JointVector::Zero();
    std::array<bool, kNumJoints> at_limit{};
    for (int k = 0; k < n; ++k) {
      while (!queue_.empty() && queue_.front().t_act_s <= state_.t_s + (k + 0.5) * h) {
        active_ = queue_.front().commands;
        queue_.pop_front();
      }
      ImpedanceCommands commands = active_;
      for (int i = 0; i < kNumJoints; ++i) {
        if (impedance_mode_[i]) commands[i] = impedance_[i];
      }
      const MotorTorques tau =
          drives_.SubStep(commands, plant_motor_, q, omega, dynamics_.MassMatrix(q),
                          dynamics_.BiasTorques(q, omega), h);
      omega += h * tau.accel_rad_s2;
      q += h * omega;
      tau_sum += tau.motor_nm;
      for (int i = 0; i < kNumJoints; ++i) {
        // A joint limit is a hard stop: the joint stays there, its speed into the stop gone.
        if (q[i] <= lower_rad_[i] || q[i] >= upper_rad_[i]) {
          q[i] = std::clamp(q[i], lower_rad_[i], upper_rad_[i]);
          omega[i] = 0.0;
        }
        const double tolerance = sim_.limit_tolerance_deg * kDeg;
        if (q[i] <= lower_rad_[i] + tolerance || q[i] >= upper_rad_[i] - tolerance) {
          at_limit[i] = true;
        }
      }
      if (cyclic_feedback()) feedback_.Sample(state_.t_s + (k + 1) * h, q, omega);
    }
    state_.t_s += sim_.control_period_s;
    state_.q_rad = q;
    state_.omega_rad_s = omega;
    state_.tau_nm = tau_sum / n;
    state_.p_W_m = ForwardKinematics(limb_, q);
    state_.contacts = Contacts{};
    state_.at_limit = at_limit;
    const bool finite = q.allFinite() && omega.allFinite() && state_.tau_nm.allFinite();
    state_.interference = !finite ? Interference::kNotFinite
                          : std::count(at_limit.begin(), at_limit.end(), true) > 0
                              ? Interference::kJointLimit
                              : Interference::kNone;
    Measure();
  }
  const LimbState& state() const override { return state_; }
  double control_period_s() const override { return sim_.control_period_s; }
  void PlaceRamp(std::optional<RampPlacement> ramp) override { ramp_ = ramp; }

  void SetVariation(const PlantVariation& variation) override {
    variation_ = variation;
    noise_rng_.seed(variation.noise_seed);
  }
  void SetImpedance(int joint, const ImpedanceCommand& command) override {
    GAITLAB_DEMAND(joint >= 0 && joint < kNumJoints);
    GAITLAB_DEMAND(command.kp_nm_per_rad >= 0 && command.kd_nm_s_per_rad >= 0);
    impedance_mode_[joint] = true;
    impedance_[joint] = command;
  }
  const LimbDynamics& dynamics() const override { return dynamics_; }
  const MotorConfig& motor() const override { return plant_motor_; }
  const LimbConfig& limb_config() const override { return limb_; }
  const std::optional<RampPlacement>& ramp() const override { return ramp_; }

 private:
  static constexpr double kDeg = std::numbers::pi / 180.0;
  struct Pending {
    double t_act_s;
    ImpedanceCommands commands;
  };

  // The plant of this attempt: PlantVariation's fields on the configured limb, load and motors.
  void ApplyVariation() {
    const VariedPlant p = variation_.Apply(limb_, load_, motor_, sensor_);
    dynamics_ = LimbDynamics(p.limb, p.load, terrain_.gravity_m_s2);
    model_ = LimbDynamics(limb_, p.model_load, terrain_.gravity_m_s2);
    plant_motor_ = p.motor;
    angle_noise_rad_ = p.angle_noise_rad;
    velocity_noise_rad_s_ = p.velocity_noise_rad_s;
  }
  void Pose(const JointVector& q_rad) {
    state_ = LimbState{};
    state_.q_rad = q_rad;
    state_.p_W_m = ForwardKinematics(limb_, q_rad);
    state_.MeasureExactly();
    controller_.Reset(q_rad);
  }
  // The host's law on the latest readings, through the wire.
  ImpedanceCommands HostCommands(const JointVector& omega_cmd) {
    const Measurement& m = state_.measured;
    const JointVector unbounded = JointVector::Constant(std::numeric_limits<double>::infinity());
    ImpedanceCommands commands =
        reference_
            ? controller_.Follow(*reference_, m.q_rad, -unbounded, unbounded)
            : controller_.Step(omega_cmd, m.q_rad, model_.BiasTorques(m.q_rad, m.omega_rad_s),
                               -unbounded, unbounded);
    for (int i = 0; i < kNumJoints; ++i) {
      commands[i] = wire_->CommandOverTheWire(motor_, i, commands[i]);
    }
    return commands;
  }
  void Measure() {
    std::normal_distribution<double> unit(0.0, 1.0);
    Measurement& m = state_.measured;
    const CyclicFeedback::Estimate truth =
        cyclic_feedback() ? feedback_.Received(state_.t_s)
                          : CyclicFeedback::Estimate{state_.q_rad, state_.omega_rad_s};
    for (int i = 0; i < kNumJoints; ++i) {
      const double q = truth.q_rad[i] + angle_noise_rad_ * unit(noise_rng_);
      const double w = truth.omega_rad_s[i] + velocity_noise_rad_s_ * unit(noise_rng_);
      const JointReading r = wire_->ReadingOverTheWire(motor_, i, {q, w, state_.tau_nm[i]});
      m.q_rad[i] = r.q_rad;
      m.omega_rad_s[i] = r.omega_rad_s;
    }
    m.endpoint_W_m = ForwardKinematics(limb_, m.q_rad)[kNumJoints];
  }

  SimConfig sim_;
  LimbConfig limb_;
  LoadConfig load_;
  TerrainConfig terrain_;
  MotorConfig motor_;
  std::shared_ptr<const WireModel> wire_;  // NoWire() unless motor.quantize
  SensorConfig sensor_;
  PlantVariation variation_;
  MotorConfig plant_motor_;
  LimbDynamics dynamics_;
  LimbDynamics model_;
  MotorController controller_;
  MotorDrives drives_;
  CyclicFeedback feedback_;  // what the host reads under odrive_cascade
  bool cyclic_feedback() const { return motor_.law() == MotorLaw::kOdriveCascade; }
  double angle_noise_rad_ = 0.0;
  double velocity_noise_rad_s_ = 0.0;
  JointVector lower_rad_, upper_rad_;
  std::optional<RampPlacement> ramp_;
  std::deque<Pending> queue_;
  ImpedanceCommands active_{};
  ImpedanceCommands impedance_{};
  std::array<bool, kNumJoints> impedance_mode_{};
  JointVector omega_cmd_ = JointVector::Zero();
  std::optional<JointReference> reference_;  // the controller's, instead of the velocity law
  std::mt19937_64 noise_rng_;
  LimbState state_;
};

}  // namespace sim2d::testing
