#include "sim2d/ik_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "sim2d/kinematics.h"

namespace sim2d {
namespace {

// Central-difference step for ∇c: the statics are smooth trigonometric sums, so 1e-6 rad leaves
// a truncation error of ~1e-12 and a round-off error of ~1e-10 N·m/rad.
constexpr double kGradientStep_rad = 1e-6;
// The `track` reference searches for the endpoint's closest path point this many lead lengths
// around itself, so a closed gait's start and end (the same place) are not confused.
constexpr double kSearchWindowLeads = 4.0;

}  // namespace

IkController::IkController(const LimbConfig& limb, const LoadConfig& load, double gravity_m_s2,
                           const ActionConfig& actions, const IkConfig& ik)
    : limb_(limb), load_(load.Modelled()), gravity_m_s2_(gravity_m_s2), actions_(actions), ik_(ik) {
  base::Check(ik_, "ik");
  base::Check(actions_, "actions");
  base::Check(limb_, "limb");
  base::Check(load_, "load");
}

void IkController::Reset(const TrackingEnv& env) {
  s_ref_m_ = 0.0;
  cycle_ = env.cycle();
  q_home_rad_ = env.q_home_rad();
}

JointVector IkController::ResolvedRate(const JointVector& q, const Eigen::Vector2d& p_ref,
                                       const Eigen::Vector2d& v_ff) const {
  const EndpointJacobianMatrix J = EndpointJacobian(limb_, q);
  const Eigen::Vector2d p = ForwardKinematics(limb_, q)[kNumJoints];
  const Eigen::Matrix2d A =
      J * J.transpose() + ik_.damping_m * ik_.damping_m * Eigen::Matrix2d::Identity();
  const Eigen::Vector2d v = ik_.kp_per_s * (p_ref - p) + v_ff;
  return J.transpose() * A.ldlt().solve(v);
}

double IkController::StaticCost(const JointVector& q) const {
  const double posture =
      q_home_rad_ ? ik_.posture_weight_nm_per_rad2 * (q - *q_home_rad_).squaredNorm() : 0.0;
  const JointPositions p = ForwardKinematics(limb_, q);
  double barrier = 0.0;
  for (int joint = 1; joint < kNumJoints; ++joint) {  // knee, ankle
    const double deficit = std::max(0.0, ik_.min_joint_height_m - p[joint].y());
    barrier += ik_.barrier_weight_nm_per_m2 * deficit * deficit;
  }
  return TorqueDifference(StaticTorques(limb_, load_, gravity_m_s2_, q)) + posture + barrier;
}

JointVector IkController::StaticCostGradient(const JointVector& q) const {
  JointVector g;
  for (int i = 0; i < kNumJoints; ++i) {
    JointVector qp = q, qm = q;
    qp[i] += kGradientStep_rad;
    qm[i] -= kGradientStep_rad;
    g[i] = (StaticCost(qp) - StaticCost(qm)) / (2 * kGradientStep_rad);
  }
  return g;
}

JointVector IkController::NullSpaceRate(const JointVector& q) const {
  if (ik_.null_space_gain == 0.0) return JointVector::Zero();
  const EndpointJacobianMatrix J = EndpointJacobian(limb_, q);
  // The exact pseudo-inverse: with damping, I − J⁺J would leak into the task space.
  const Eigen::Matrix<double, kNumJoints, 2> J_pinv = J.transpose() * (J * J.transpose()).inverse();
  const Eigen::Matrix3d N = Eigen::Matrix3d::Identity() - J_pinv * J;
  return ik_.null_space_gain * N * (-StaticCostGradient(q));
}

JointVector IkController::Limit(const JointVector& omega) const {
  const double limit = std::min(ik_.max_speed_rad_s, limb_.velocity_limit_rad_s);
  const double peak = omega.cwiseAbs().maxCoeff();
  JointVector out = peak > limit ? JointVector(omega * (limit / peak)) : omega;
  if (ik_.quantize) {
    for (int i = 0; i < kNumJoints; ++i) {
      double best = actions_.levels_rad_s.front();
      for (double level : actions_.levels_rad_s) {
        if (std::abs(level - out[i]) < std::abs(best - out[i])) best = level;
      }
      out[i] = best;
    }
  }
  return out;
}

JointVector IkController::Command(const TrackingEnv& env) {
  const LimbState& s = env.limb_state();
  const Eigen::Vector2d p = s.endpoint_W_m();
  Eigen::Vector2d p_ref = env.target().p_W_m;
  Eigen::Vector2d v_ff = Eigen::Vector2d::Zero();
  if (ik_.mode == "track") {
    if (env.cycle() != cycle_) Reset(env);
    const GaitPath& path = env.path();
    const double dt = env.control_period_s();
    const double window = kSearchWindowLeads * ik_.max_lead_m;
    const double s_closest = path.ArcLengthOf(p, s_ref_m_ - window, s_ref_m_ + window);
    // The reference runs at the set speed but waits when the limb falls behind by max_lead_m.
    const double s_next =
        std::clamp(std::min(s_ref_m_ + ik_.path_speed_m_s * dt, s_closest + ik_.max_lead_m),
                   s_ref_m_, path.length());
    p_ref = path.PointAt(s_ref_m_);
    v_ff = (s_next - s_ref_m_) / dt * path.TangentAt(s_ref_m_);
    s_ref_m_ = s_next;
  }
  return Limit(ResolvedRate(s.q_rad, p_ref, v_ff) + NullSpaceRate(s.q_rad));
}

}  // namespace sim2d
