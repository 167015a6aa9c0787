#pragma once
/// The inverse-kinematics baseline (issue 7): resolved-rate control through the same TrackingEnv
/// and Limb as the DQN, so its tracking and torque numbers compare one to one.
///
///     q̇ = J⁺(kp·(p_ref − p) + v_ff)            damped least squares, J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹
///     q̇ += α(I − J⁺J)(−∇c(q))                  optional null-space torque balancing, exact J⁺
///     q̇ scaled down to |q̇_i| ≤ max speed        (the direction is kept), optionally quantised
///
/// with c(q) the static torque difference (docs/design.md §5's mean | |τi| − |τj| | of the analytic
/// static torques) plus a posture term that keeps the limb near its home posture and a barrier that
/// keeps the knee and ankle off the ground. Use:
///
///     sim2d::IkController ik(limb_config, load, terrain.gravity_m_s2, task.actions, ik_config);
///     env.Reset(); ik.Reset(env);
///     while (!r.done()) r = env.StepCommand(ik.Command(env));

#include <optional>

#include <Eigen/Core>

#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/task_config.h"
#include "sim2d/tracking_env.h"

namespace sim2d {

class IkController {
 public:
  /// Checks the configs (base::Check). The load and gravity give the statics of the null-space
  /// cost.
  /// @throws std::invalid_argument naming the field.
  IkController(const LimbConfig& limb, const LoadConfig& load, double gravity_m_s2,
               const ActionConfig& actions, const IkConfig& ik);

  /// Restarts the reference at the start of the env's path; call after env.Reset() and after
  /// env.ContinueNextCycle().
  void Reset(const TrackingEnv& env);
  /// The joint speed command for the env's current state, rad/s (for env.StepCommand).
  JointVector Command(const TrackingEnv& env);

  /// The damped least-squares resolved rate J⁺(kp·(p_ref − p(q)) + v_ff), rad/s, unclamped.
  JointVector ResolvedRate(const JointVector& q_rad, const Eigen::Vector2d& p_ref_W_m,
                           const Eigen::Vector2d& v_ff_W_m_s) const;
  /// The null-space torque-balancing rate α(I − J⁺J)(−∇c(q)) with the exact J⁺, rad/s.
  JointVector NullSpaceRate(const JointVector& q_rad) const;
  /// The null-space cost at q, N·m: the torque difference of the static torques, plus the posture
  /// term w·|q − q_home|² (q_home from the last Reset; none before), plus the barrier that keeps
  /// the knee and the ankle min_joint_height_m above the ground.
  double StaticCost(const JointVector& q_rad) const;
  /// ∇ of StaticCost by central differences, N·m/rad (piecewise smooth: |·| kinks are rare).
  JointVector StaticCostGradient(const JointVector& q_rad) const;
  /// Scales q̇ so no joint exceeds the max speed, then quantises it to the action levels if set.
  JointVector Limit(const JointVector& omega_rad_s) const;

  /// The reference's arc length along the env's path (`track` mode), m.
  double reference_arc_length_m() const { return s_ref_m_; }
  const IkConfig& config() const { return ik_; }

 private:
  LimbConfig limb_;
  LoadConfig load_;  // as the controller models it (load.model_mass_kg)
  double gravity_m_s2_;
  ActionConfig actions_;
  IkConfig ik_;
  double s_ref_m_ = 0.0;
  int cycle_ = -1;
  std::optional<JointVector> q_home_rad_;
};

}  // namespace sim2d
