#pragma once
/// A kinematic stand-in for the Box2D limb, for the task's tests: joint angles integrate the
/// commanded speeds exactly, positions come from the reference forward kinematics, torques are the
/// static gravity torques of the pose (or a test's override), contacts come from simple geometry
/// (a link's segment below the ground line or inside the ramp's trapezoid).

#include <optional>

#include "sim2d/gait.h"
#include "sim2d/kinematics.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"

namespace sim2d::testing {

class FakeLimb final : public Limb {
 public:
  explicit FakeLimb(LimbConfig limb = {}, TerrainConfig terrain = {}, LoadConfig load = {},
                    double control_period_s = 0.01)
      : limb_(limb), terrain_(terrain), load_(load), dt_(control_period_s) {}

  void Reset(const JointVector& q_home_rad) override {
    ++reset_count;
    state_ = LimbState{};
    state_.q_rad = q_home_rad;
    cmd_.setZero();
    Update();
  }
  void Command(const JointVector& omega_cmd_rad_s) override { cmd_ = omega_cmd_rad_s; }
  /// Moves at the reference's speed, as Command does, and keeps the reference.
  void CommandReference(const JointReference& reference) override {
    cmd_ = reference.omega_rad_s;
    reference_ = reference;
  }
  void Advance() override {
    state_.q_rad += cmd_ * dt_;
    state_.omega_rad_s = cmd_;
    state_.t_s += dt_;
    ++advance_count;
    Update();
  }
  const LimbState& state() const override { return state_; }
  double control_period_s() const override { return dt_; }
  void PlaceRamp(std::optional<RampPlacement> ramp) override {
    ramp_.reset();
    if (ramp) ramp_ = RampGeometry::FromTerrain(terrain_, ramp->x0_m);
    ++ramp_calls;
  }

  const std::optional<RampGeometry>& ramp() const { return ramp_; }
  const JointVector& command() const { return cmd_; }
  /// The last CommandReference's reference, if any.
  const std::optional<JointReference>& reference() const { return reference_; }

  // Test hooks.
  std::optional<JointVector> tau_override;  ///< torques reported instead of the static ones
  Interference force_interference = Interference::kNone;  ///< reported when set
  int reset_count = 0;
  int advance_count = 0;
  int ramp_calls = 0;

 private:
  void Update() {
    state_.p_W_m = ForwardKinematics(limb_, state_.q_rad);
    state_.tau_nm = tau_override ? *tau_override
                                 : StaticTorques(limb_, load_, terrain_.gravity_m_s2, state_.q_rad);
    constexpr int kSamples = 16;
    state_.contacts = Contacts{};
    for (int link = 0; link < kNumJoints; ++link) {
      for (int k = 0; k <= kSamples; ++k) {
        const double t = static_cast<double>(k) / kSamples;
        const Eigen::Vector2d p = (1 - t) * state_.p_W_m[link] + t * state_.p_W_m[link + 1];
        if (p.y() <= 0.0) state_.contacts.ground[link] = true;
        if (ramp_ && ramp_->DistanceToRamp(p) <= 0.0) state_.contacts.ramp[link] = true;
      }
    }
    state_.interference = force_interference;
    for (int i = 0; i < kNumJoints; ++i) {
      constexpr double kDeg = 3.14159265358979323846 / 180.0;
      state_.at_limit[i] = state_.q_rad[i] <= limb_.joint_lower_deg[i] * kDeg ||
                           state_.q_rad[i] >= limb_.joint_upper_deg[i] * kDeg;
      if (state_.at_limit[i] && state_.interference == Interference::kNone) {
        state_.interference = Interference::kJointLimit;
      }
    }
    for (int link = 0; link + 1 < kNumJoints; ++link) {
      if ((state_.contacts.ground[link] || state_.contacts.ramp[link]) &&
          state_.interference == Interference::kNone) {
        state_.interference = Interference::kLinkOnTerrain;
      }
    }
    state_.MeasureExactly();
  }

  LimbConfig limb_;
  TerrainConfig terrain_;
  LoadConfig load_;
  double dt_;
  LimbState state_;
  JointVector cmd_ = JointVector::Zero();
  std::optional<JointReference> reference_;
  std::optional<RampGeometry> ramp_;
};

}  // namespace sim2d::testing
