// Reference mechanics: forward kinematics, Jacobian, statics and Newton–Euler inverse dynamics.
#include "sim2d/kinematics.h"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "sim2d/dynamics.h"

namespace sim2d {
namespace {

constexpr double kPi = std::numbers::pi;

JointVector RandomPose(std::mt19937_64& rng, const LimbConfig& limb) {
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) {
    std::uniform_real_distribution<double> u(limb.joint_lower_deg[i] * kPi / 180,
                                             limb.joint_upper_deg[i] * kPi / 180);
    q[i] = u(rng);
  }
  return q;
}

LoadConfig Load(double mass_kg, const char* mode) {
  LoadConfig load;
  load.mass_kg = mass_kg;
  load.mode = mode;
  return load;
}

TEST(Kinematics, HangingStraightDownAndHorizontal) {
  const LimbConfig limb;
  const JointPositions down = ForwardKinematics(limb, JointVector::Zero());
  EXPECT_NEAR(down[0].y(), limb.hip_height_m, 1e-12);
  EXPECT_NEAR(down[3].x(), 0.0, 1e-12);
  EXPECT_NEAR(down[3].y(), limb.hip_height_m - 0.48, 1e-12);
  const JointPositions forward = ForwardKinematics(limb, JointVector(kPi / 2, 0, 0));
  EXPECT_NEAR(forward[3].x(), 0.48, 1e-12);
  EXPECT_NEAR(forward[3].y(), limb.hip_height_m, 1e-12);
  // Knee bent a quarter counter-clockwise: the shank points forward from below the hip.
  const JointPositions bent = ForwardKinematics(limb, JointVector(0, kPi / 2, 0));
  EXPECT_NEAR(bent[2].x(), 0.20, 1e-12);
  EXPECT_NEAR(bent[2].y(), limb.hip_height_m - 0.20, 1e-12);
}

TEST(Kinematics, LinkDescriptionsAreUniformRods) {
  const LimbConfig limb;
  const auto links = LinkDescriptions(limb);
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_DOUBLE_EQ(links[i].length_m, limb.link_length_m[i]);
    EXPECT_DOUBLE_EQ(links[i].mass_kg, limb.link_mass_kg[i]);
    EXPECT_DOUBLE_EQ(links[i].com_m, 0.5 * limb.link_length_m[i]);
  }
}

TEST(Kinematics, JacobianEqualsFiniteDifferences) {
  const LimbConfig limb;
  std::mt19937_64 rng(1);
  constexpr double kStep = 1e-6;
  double worst = 0;
  for (int n = 0; n < 100; ++n) {
    const JointVector q = RandomPose(rng, limb);
    const EndpointJacobianMatrix jacobian = EndpointJacobian(limb, q);
    for (int j = 0; j < kNumJoints; ++j) {
      const JointVector dq = kStep * JointVector::Unit(j);
      const Eigen::Vector2d fd =
          (ForwardKinematics(limb, q + dq)[3] - ForwardKinematics(limb, q - dq)[3]) / (2 * kStep);
      worst = std::max(worst, (fd - jacobian.col(j)).norm());
    }
  }
  std::cout << "[ jacobian ] worst |J - FD| = " << worst << " m/rad\n";
  EXPECT_LT(worst, 1e-8);
}

TEST(Kinematics, HorizontalLegNeedsCounterClockwiseHipTorque) {
  const LimbConfig limb;
  const double g = 9.81;
  const JointVector tau = StaticTorques(limb, Load(3.0, "fused"), g, JointVector(kPi / 2, 0, 0));
  // Every mass sits forward of every joint: τ = g Σ m·x.
  const double expected_hip = g * (0.6 * 0.10 + 0.4 * 0.30 + 0.2 * 0.44 + 3.0 * 0.48);
  EXPECT_NEAR(tau[0], expected_hip, 1e-9);
  EXPECT_GT(tau[0], 0);
  EXPECT_NEAR(tau[2], g * (0.2 * 0.04 + 3.0 * 0.08), 1e-9);
}

// The static torques (moments of the weights) equal the Newton–Euler dynamics at rest.
TEST(Dynamics, StaticsEqualInverseDynamicsAtRest) {
  const LimbConfig limb;
  std::mt19937_64 rng(2);
  for (const char* mode : {"fused", "force"}) {
    for (double mass : {0.0, 3.0, 7.0}) {
      const LoadConfig load = Load(mass, mode);
      const LimbDynamics dynamics(limb, load, 9.81);
      for (int n = 0; n < 50; ++n) {
        const JointVector q = RandomPose(rng, limb);
        const JointVector statics = StaticTorques(limb, load, 9.81, q);
        const JointVector id =
            dynamics.InverseDynamics(q, JointVector::Zero(), JointVector::Zero());
        EXPECT_LT((statics - id).norm(), 1e-9) << mode << " " << mass << " kg";
        EXPECT_LT((statics - dynamics.GravityTorques(q)).norm(), 1e-9);
      }
    }
  }
}

// With the load as a force, the difference to the unloaded limb is Jᵀ·(0, m·g).
TEST(Dynamics, ForceModeAddsJacobianTransposeLoad) {
  const LimbConfig limb;
  const LimbDynamics loaded(limb, Load(7.0, "force"), 9.81);
  const LimbDynamics bare(limb, Load(0.0, "force"), 9.81);
  std::mt19937_64 rng(3);
  for (int n = 0; n < 20; ++n) {
    const JointVector q = RandomPose(rng, limb);
    const JointVector qd = JointVector::Random(), qdd = JointVector::Random();
    const JointVector expected =
        bare.InverseDynamics(q, qd, qdd) +
        EndpointJacobian(limb, q).transpose() * Eigen::Vector2d(0, 7.0 * 9.81);
    EXPECT_LT((loaded.InverseDynamics(q, qd, qdd) - expected).norm(), 1e-9);
  }
}

TEST(Dynamics, MassMatrixIsSymmetricPositiveDefiniteAndGivesKineticEnergy) {
  const LimbConfig limb;
  std::mt19937_64 rng(4);
  for (double mass : {0.0, 7.0}) {
    const LimbDynamics dynamics(limb, Load(mass, "fused"), 9.81);
    for (int n = 0; n < 50; ++n) {
      const JointVector q = RandomPose(rng, limb);
      const MassMatrix3 m = dynamics.MassMatrix(q);
      EXPECT_LT((m - m.transpose()).norm(), 1e-12 * m.norm());
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<MassMatrix3>(m).eigenvalues().minCoeff(), 0);
      const JointVector qd = JointVector::Random();
      EXPECT_NEAR(0.5 * qd.dot(m * qd), dynamics.KineticEnergy(q, qd), 1e-12);
    }
  }
}

// Power balance along a random smooth motion: τ·q̇ = d/dt (T + V), the energies computed directly
// from link velocities and heights, independently of the recursion.
TEST(Dynamics, InverseDynamicsPowerEqualsEnergyRate) {
  const LimbConfig limb;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> amp(0.2, 1.0), freq(0.5, 2.0), phase(0, 2 * kPi);
  for (const char* mode : {"fused", "force"}) {
    for (double mass : {0.0, 3.0, 7.0}) {
      const LimbDynamics dynamics(limb, Load(mass, mode), 9.81);
      JointVector a, w, ph, q0;
      for (int i = 0; i < kNumJoints; ++i) {
        a[i] = amp(rng);
        w[i] = 2 * kPi * freq(rng);
        ph[i] = phase(rng);
      }
      q0 << 0.3, -0.8, 0.4;
      auto q_of = [&](double t) {
        return JointVector(q0 + a.cwiseProduct((w * t + ph).array().sin().matrix()));
      };
      auto qd_of = [&](double t) {
        return JointVector(a.cwiseProduct(w).cwiseProduct((w * t + ph).array().cos().matrix()));
      };
      auto qdd_of = [&](double t) {
        return JointVector(
            -a.cwiseProduct(w).cwiseProduct(w).cwiseProduct((w * t + ph).array().sin().matrix()));
      };
      auto energy = [&](double t) {
        return dynamics.KineticEnergy(q_of(t), qd_of(t)) + dynamics.PotentialEnergy(q_of(t));
      };
      constexpr double kDt = 1e-5;
      double worst = 0, scale = 0;
      for (double t = 0; t < 2.0; t += 0.01) {
        const double power = dynamics.InverseDynamics(q_of(t), qd_of(t), qdd_of(t)).dot(qd_of(t));
        const double rate = (energy(t + kDt) - energy(t - kDt)) / (2 * kDt);
        worst = std::max(worst, std::abs(power - rate));
        scale = std::max(scale, std::abs(power));
      }
      std::cout << "[ power ] " << mode << " " << mass << " kg: worst |tau.qd - dE/dt| = " << worst
                << " W of peak " << scale << " W\n";
      EXPECT_LT(worst, 1e-5 * scale + 1e-9);
    }
  }
}

}  // namespace
}  // namespace sim2d
