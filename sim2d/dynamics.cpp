#include "sim2d/dynamics.h"

#include <cmath>

#include "base/demand.h"

namespace sim2d {
namespace {

// A uniform rod of mass m and length L has inertia m·L²/12 about its centre.
constexpr double kRodInertiaFactor = 1.0 / 12.0;

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d Along(double theta_rad) {
  return {std::sin(theta_rad), -std::cos(theta_rad)};
}
// d/dθ of Along(θ): the link's direction turned a quarter counter-clockwise.
Eigen::Vector2d Across(double theta_rad) {
  return {std::cos(theta_rad), std::sin(theta_rad)};
}

}  // namespace

LimbDynamics::LimbDynamics(const LimbConfig& limb, const LoadConfig& load, double gravity_m_s2)
    : limb_(limb), gravity_m_s2_(gravity_m_s2) {
  GAITLAB_DEMAND(load.mode == "fused" || load.mode == "force");
  const std::array<LinkInfo, kNumJoints> info = LinkDescriptions(limb);
  for (int i = 0; i < kNumJoints; ++i) {
    RigidLink& link = links_[i];
    link.length_m = info[i].length_m;
    link.mass_kg = info[i].mass_kg;
    link.com_m = info[i].com_m;
    link.inertia_com_kg_m2 =
        kRodInertiaFactor * info[i].mass_kg * info[i].length_m * info[i].length_m;
  }
  RigidLink& foot = links_[kNumJoints - 1];
  if (load.mode == "fused") {
    // The payload is a point mass at the endpoint, rigidly part of the foot.
    const double m = foot.mass_kg + load.mass_kg;
    const double com = (foot.mass_kg * foot.com_m + load.mass_kg * foot.length_m) / m;
    const double d_rod = foot.com_m - com;
    const double d_payload = foot.length_m - com;
    foot.inertia_com_kg_m2 += foot.mass_kg * d_rod * d_rod + load.mass_kg * d_payload * d_payload;
    foot.mass_kg = m;
    foot.com_m = com;
  } else {
    endpoint_weight_n_ = load.mass_kg * gravity_m_s2;
  }
  for (RigidLink& link : links_) {
    link.inertia_joint_kg_m2 = link.inertia_com_kg_m2 + link.mass_kg * link.com_m * link.com_m;
  }
}

JointVector LimbDynamics::NewtonEuler(const JointVector& q_rad, const JointVector& qd_rad_s,
                                      const JointVector& qdd_rad_s2, double gravity_m_s2,
                                      double endpoint_weight_n) const {
  // Forward pass: absolute angular rates and the accelerations of each joint and centre of mass.
  std::array<Eigen::Vector2d, kNumJoints + 1> p{};    // joint positions (hip relative), m
  std::array<Eigen::Vector2d, kNumJoints> c{};        // centres of mass, m
  std::array<Eigen::Vector2d, kNumJoints> a_c{};      // centre-of-mass accelerations, m/s²
  std::array<double, kNumJoints> alpha{};             // absolute angular accelerations, rad/s²
  Eigen::Vector2d a_joint = Eigen::Vector2d::Zero();  // acceleration of the link's upper joint
  p[0] = Eigen::Vector2d::Zero();
  double theta = 0.0, omega = 0.0, alpha_abs = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    theta += q_rad[i];
    omega += qd_rad_s[i];
    alpha_abs += qdd_rad_s2[i];
    alpha[i] = alpha_abs;
    const Eigen::Vector2d u = Along(theta);
    // Point at distance d along the link: a = a_joint + d·(α·n − ω²·u).
    const Eigen::Vector2d rel_acc = alpha_abs * Across(theta) - omega * omega * u;
    const RigidLink& link = links_[i];
    c[i] = p[i] + link.com_m * u;
    a_c[i] = a_joint + link.com_m * rel_acc;
    p[i + 1] = p[i] + link.length_m * u;
    a_joint += link.length_m * rel_acc;
  }
  // Backward pass: f_i is the force link i−1 exerts on link i at joint i, τ_i the motor torque.
  // The load acts on the foot as an external force (0, −w), i.e. as if a "link 4" pulled it.
  const Eigen::Vector2d g_W(0.0, -gravity_m_s2);
  Eigen::Vector2d f_below(0.0, endpoint_weight_n);
  double tau_below = 0.0;
  JointVector tau;
  for (int i = kNumJoints - 1; i >= 0; --i) {
    const RigidLink& link = links_[i];
    const Eigen::Vector2d f = link.mass_kg * (a_c[i] - g_W) + f_below;
    tau[i] = link.inertia_com_kg_m2 * alpha[i] + tau_below - Cross(p[i] - c[i], f) +
             Cross(p[i + 1] - c[i], f_below);
    f_below = f;
    tau_below = tau[i];
  }
  return tau;
}

JointVector LimbDynamics::InverseDynamics(const JointVector& q_rad, const JointVector& qd_rad_s,
                                          const JointVector& qdd_rad_s2) const {
  return NewtonEuler(q_rad, qd_rad_s, qdd_rad_s2, gravity_m_s2_, endpoint_weight_n_);
}

MassMatrix3 LimbDynamics::MassMatrix(const JointVector& q_rad) const {
  // Column j of M is the torque that produces a unit q̈_j at rest without gravity or load.
  MassMatrix3 mass;
  for (int j = 0; j < kNumJoints; ++j) {
    mass.col(j) = NewtonEuler(q_rad, JointVector::Zero(), JointVector::Unit(j), 0.0, 0.0);
  }
  return mass;
}

JointVector LimbDynamics::BiasTorques(const JointVector& q_rad, const JointVector& qd_rad_s) const {
  return NewtonEuler(q_rad, qd_rad_s, JointVector::Zero(), gravity_m_s2_, endpoint_weight_n_);
}

JointVector LimbDynamics::GravityTorques(const JointVector& q_rad) const {
  return BiasTorques(q_rad, JointVector::Zero());
}

double LimbDynamics::KineticEnergy(const JointVector& q_rad, const JointVector& qd_rad_s) const {
  double energy = 0.0;
  double theta = 0.0, omega = 0.0;
  Eigen::Vector2d v_joint = Eigen::Vector2d::Zero();
  for (int i = 0; i < kNumJoints; ++i) {
    theta += q_rad[i];
    omega += qd_rad_s[i];
    const RigidLink& link = links_[i];
    const Eigen::Vector2d v_com = v_joint + link.com_m * omega * Across(theta);
    energy +=
        0.5 * link.mass_kg * v_com.squaredNorm() + 0.5 * link.inertia_com_kg_m2 * omega * omega;
    v_joint += link.length_m * omega * Across(theta);
  }
  return energy;
}

double LimbDynamics::PotentialEnergy(const JointVector& q_rad) const {
  double energy = 0.0;
  double theta = 0.0;
  double y_joint = limb_.hip_height_m;
  for (int i = 0; i < kNumJoints; ++i) {
    theta += q_rad[i];
    const RigidLink& link = links_[i];
    energy += link.mass_kg * gravity_m_s2_ * (y_joint - link.com_m * std::cos(theta));
    y_joint -= link.length_m * std::cos(theta);
  }
  return energy + endpoint_weight_n_ * y_joint;
}

}  // namespace sim2d
