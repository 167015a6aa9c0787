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

namespace {
// Checks the configs before a member is built from them (LimbDynamics demands valid ones).
const LimbConfig& Checked(const LimbConfig& limb, const LoadConfig& load, const MotorConfig& motor,
                          const ActionConfig& actions, const IkConfig& ik) {
  base::Check(ik, "ik");
  base::Check(actions, "actions");
  base::Check(limb, "limb");
  base::Check(load, "load");
  base::Check(motor, "motor");
  return limb;
}
}  // namespace

IkController::IkController(const LimbConfig& limb, const LoadConfig& load, double gravity_m_s2,
                           const MotorConfig& motor, const ActionConfig& actions,
                           const IkConfig& ik)
    : limb_(Checked(limb, load, motor, actions, ik)),
      load_(load.Modelled()),
      gravity_m_s2_(gravity_m_s2),
      model_(limb, load.Modelled(), gravity_m_s2),
      motor_(motor),
      actions_(actions),
      ik_(ik) {}

void IkController::Reset(const TrackingEnv& env) {
  s_ref_m_ = 0.0;
  cycle_ = env.cycle();
  q_home_rad_ = env.q_home_rad();
  // A chained cycle's reference goes on from the last one's, whose end is this one's start.
  if (env.cycle() == 0 || !q_ref_rad_) {
    q_ref_rad_ = env.limb_state().measured.q_rad;
    qd_ref_rad_s_.setZero();
    qdd_ref_rad_s2_.setZero();
    tau_integral_nm_.setZero();
  }
}

JointVector IkController::FeedForwardTorque(const JointVector& q, const JointVector& qd,
                                            const JointVector& qdd) const {
  const JointVector armature = Eigen::Map<const JointVector>(motor_.armature_kg_m2.data());
  return model_.InverseDynamics(q, qd, qdd) + armature.cwiseProduct(qdd) +
         FrictionTorques(motor_, qd);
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

IkController::PathTarget IkController::NextPathTarget(const TrackingEnv& env) {
  PathTarget t{env.target().p_W_m, Eigen::Vector2d::Zero()};
  if (ik_.mode == "track") {
    if (env.cycle() != cycle_) Reset(env);
    const GaitPath& path = env.path();
    const double dt = env.control_period_s();
    const double window = kSearchWindowLeads * ik_.max_lead_m;
    const double s_closest =
        path.ArcLengthOf(env.limb_state().endpoint_W_m(), s_ref_m_ - window, s_ref_m_ + window);
    // The reference runs at the set speed but waits when the limb falls behind by max_lead_m.
    const double s_next =
        std::clamp(std::min(s_ref_m_ + ik_.path_speed_m_s * dt, s_closest + ik_.max_lead_m),
                   s_ref_m_, path.length());
    t.p_W_m = path.PointAt(s_ref_m_);
    t.v_W_m_s = (s_next - s_ref_m_) / dt * path.TangentAt(s_ref_m_);
    s_ref_m_ = s_next;
  }
  return t;
}

JointVector IkController::Command(const TrackingEnv& env) {
  const PathTarget t = NextPathTarget(env);
  const JointVector& q = env.limb_state().q_rad;
  return Limit(ResolvedRate(q, t.p_W_m, t.v_W_m_s) + NullSpaceRate(q));
}

JointReference IkController::Reference(const TrackingEnv& env) {
  if (!q_ref_rad_) Reset(env);
  const PathTarget t = NextPathTarget(env);
  const JointVector q = *q_ref_rad_;
  const JointVector qd = Limit(ResolvedRate(q, t.p_W_m, t.v_W_m_s) + NullSpaceRate(q));
  const double dt = env.control_period_s();
  qdd_ref_rad_s2_ += dt / (ik_.accel_filter_s + dt) * ((qd - qd_ref_rad_s_) / dt - qdd_ref_rad_s2_);
  const JointVector& qdd = qdd_ref_rad_s2_;
  const JointVector q_lead = q + ik_.reference_lead_s * qd;
  // Integral action on the lag the readings show behind the reference of their time.
  const JointVector lag = q - env.limb_state().measured.q_rad;
  for (int j = 0; j < kNumJoints; ++j) {
    tau_integral_nm_[j] =
        std::clamp(tau_integral_nm_[j] + dt * ik_.integral_per_s * motor_.kp_nm_per_rad[j] * lag[j],
                   -ik_.integral_limit_nm, ik_.integral_limit_nm);
  }
  JointReference r{q_lead, qd, FeedForwardTorque(q_lead, qd, qdd) + tau_integral_nm_};
  q_ref_rad_ = q + dt * qd;
  qd_ref_rad_s_ = qd;
  return r;
}

}  // namespace sim2d
