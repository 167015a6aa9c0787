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
/// keeps the knee and ankle off the ground.
///
/// `ik.command: impedance` (issue 24) commands the whole motor interface: the rate is that of a
/// joint reference q_r, evaluated at q_r itself (p = p(q_r)) and integrated, q_r ← q_r + Δt·q̇;
/// each step sends p_ref = q_r + lead·q̇, ω_ref = q̇ and τ_ff = the controller model's inverse
/// dynamics M(q)q̈ + C(q, q̇)q̇ + g(q) (the modelled payload) + the rotors' armature·q̈ + friction(q̇)
/// at that reference, q̈ the rate's change over the step. The motors' PD then corrects only what
/// the model misses. `ik.command: velocity` sends q̇ of the measured posture as a speed through the
/// host's velocity law, as the DQN does. Use:
///
///     sim2d::IkController ik(limb_config, load, terrain.gravity_m_s2, motor, task.actions,
///     ik_config); env.Reset(); ik.Reset(env); while (!r.done()) r =
///     env.StepReference(ik.Reference(env));  // velocity: StepCommand(Command)

#include <optional>

#include <Eigen/Core>

#include "sim2d/dynamics.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"
#include "sim2d/task_config.h"
#include "sim2d/tracking_env.h"

namespace sim2d {

class IkController {
 public:
  /// Checks the configs (base::Check). The load (as modelled) and gravity give the statics of the
  /// null-space cost and, with the motors' armature and friction, the feed-forward torque.
  /// @throws std::invalid_argument naming the field.
  IkController(const LimbConfig& limb, const LoadConfig& load, double gravity_m_s2,
               const MotorConfig& motor, const ActionConfig& actions, const IkConfig& ik);

  /// Restarts the reference at the start of the env's path; call after env.Reset() and after
  /// env.ContinueNextCycle(). The joint reference starts at the measured posture in an attempt's
  /// first cycle and goes on from where it stands in a chained one.
  void Reset(const TrackingEnv& env);
  /// The joint speed command for the env's current state, rad/s (`ik.command: velocity`, for
  /// env.StepCommand).
  JointVector Command(const TrackingEnv& env);
  /// The motors' reference for the env's current state (`ik.command: impedance`, for
  /// env.StepReference); advances the joint reference by one control period.
  JointReference Reference(const TrackingEnv& env);

  /// The torque that moves the modelled limb along (q, q̇, q̈), N·m: the links' and the modelled
  /// payload's inverse dynamics, plus the rotors' armature·q̈ and the joints' friction at q̇.
  JointVector FeedForwardTorque(const JointVector& q_rad, const JointVector& qd_rad_s,
                                const JointVector& qdd_rad_s2) const;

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
  /// The joint reference (`ik.command: impedance`), rad; nullopt before the first Reset.
  const std::optional<JointVector>& joint_reference_rad() const { return q_ref_rad_; }
  const IkConfig& config() const { return ik_; }

 private:
  struct PathTarget {
    Eigen::Vector2d p_W_m;
    Eigen::Vector2d v_W_m_s;  // feed-forward
  };
  // The endpoint's target this step and its velocity; advances the `track` reference along the
  // path (waiting when the measured endpoint falls behind).
  PathTarget NextPathTarget(const TrackingEnv& env);

  LimbConfig limb_;
  LoadConfig load_;  // as the controller models it (load.model_mass_kg)
  double gravity_m_s2_;
  LimbDynamics model_;  // the limb and load as modelled
  MotorConfig motor_;
  ActionConfig actions_;
  IkConfig ik_;
  double s_ref_m_ = 0.0;
  int cycle_ = -1;
  std::optional<JointVector> q_home_rad_;
  std::optional<JointVector> q_ref_rad_;               // the joint reference (impedance)
  JointVector qd_ref_rad_s_ = JointVector::Zero();     // its last rate
  JointVector qdd_ref_rad_s2_ = JointVector::Zero();   // its filtered acceleration
  JointVector tau_integral_nm_ = JointVector::Zero();  // τ_I
};

}  // namespace sim2d
