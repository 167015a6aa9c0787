#include "sim2d/kinematics.h"

#include <cmath>

namespace sim2d {
namespace {

// A uniform rod's centre of mass sits at half its length.
constexpr double kUniformRodComFraction = 0.5;

Eigen::Vector2d LinkDirection(double theta_rad) {
  return {std::sin(theta_rad), -std::cos(theta_rad)};
}

}  // namespace

std::array<LinkInfo, kNumJoints> LinkDescriptions(const LimbConfig& limb) {
  std::array<LinkInfo, kNumJoints> links{};
  for (int i = 0; i < kNumJoints; ++i) {
    links[i].length_m = limb.link_length_m[i];
    links[i].mass_kg = limb.link_mass_kg[i];
    links[i].com_m = kUniformRodComFraction * limb.link_length_m[i];
  }
  return links;
}

JointVector AbsoluteAngles(const JointVector& q_rad) {
  JointVector theta;
  double sum = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    sum += q_rad[i];
    theta[i] = sum;
  }
  return theta;
}

JointPositions ForwardKinematics(const LimbConfig& limb, const JointVector& q_rad) {
  const JointVector theta = AbsoluteAngles(q_rad);
  JointPositions p{};
  p[0] = Eigen::Vector2d(0.0, limb.hip_height_m);
  for (int i = 0; i < kNumJoints; ++i) {
    p[i + 1] = p[i] + limb.link_length_m[i] * LinkDirection(theta[i]);
  }
  return p;
}

EndpointJacobianMatrix EndpointJacobian(const LimbConfig& limb, const JointVector& q_rad) {
  const JointPositions p = ForwardKinematics(limb, q_rad);
  // Turning joint j moves every point below it on a circle about J_j: dp/dq_j = ẑ × (p_E − p_j).
  EndpointJacobianMatrix jacobian;
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d r = p[kNumJoints] - p[j];
    jacobian.col(j) = Eigen::Vector2d(-r.y(), r.x());
  }
  return jacobian;
}

JointVector StaticTorques(const LimbConfig& limb, const LoadConfig& load, double gravity_m_s2,
                          const JointVector& q_rad) {
  const JointPositions p = ForwardKinematics(limb, q_rad);
  const std::array<LinkInfo, kNumJoints> links = LinkDescriptions(limb);
  const JointVector theta = AbsoluteAngles(q_rad);
  // A weight m·g at horizontal offset dx from joint i pulls with moment −m·g·dx; the motor holds it
  // with +m·g·dx. Joint i carries every link from i down, and the payload.
  JointVector tau = JointVector::Zero();
  for (int i = 0; i < kNumJoints; ++i) {
    double moment = load.mass_kg * (p[kNumJoints].x() - p[i].x());
    for (int j = i; j < kNumJoints; ++j) {
      const double x_com = p[j].x() + links[j].com_m * std::sin(theta[j]);
      moment += links[j].mass_kg * (x_com - p[i].x());
    }
    tau[i] = gravity_m_s2 * moment;
  }
  return tau;
}

}  // namespace sim2d
