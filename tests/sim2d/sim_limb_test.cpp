// The Box2D limb: its bodies, motors, contacts and determinism, checked against the reference
// mechanics of kinematics.h / dynamics.h.
#include "sim2d/sim_limb.h"

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "sim2d/dynamics.h"
#include "sim2d/kinematics.h"

namespace sim2d {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

LoadConfig Load(double mass_kg, const char* mode = "fused") {
  LoadConfig load;
  load.mass_kg = mass_kg;
  load.mode = mode;
  return load;
}

SimLimb MakeLimb(double mass_kg = 0.0, const char* mode = "fused", SimConfig sim = {}) {
  return SimLimb(sim, LimbConfig{}, Load(mass_kg, mode), TerrainConfig{});
}

// Smallest distance from point p to segment ab.
double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// A pose well inside the joint limits, every point of the limb at least `clearance_m` above the
// ground and the foot far from the thigh: nothing touches.
JointVector RandomFreePose(std::mt19937_64& rng, const LimbConfig& limb,
                           double clearance_m = 0.05) {
  for (;;) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) {
      std::uniform_real_distribution<double> u((limb.joint_lower_deg[i] + 10) * kDeg,
                                               (limb.joint_upper_deg[i] - 10) * kDeg);
      q[i] = u(rng);
    }
    const JointPositions p = ForwardKinematics(limb, q);
    bool ok = true;
    for (const auto& pt : p) ok = ok && pt.y() > clearance_m;
    // The foot segment keeps clear of the thigh segment.
    for (const auto& pt : {p[2], p[3]}) ok = ok && SegmentDistance(pt, p[0], p[1]) > 0.05;
    ok = ok && SegmentDistance(p[1], p[2], p[3]) > 0.05;
    if (ok) return q;
  }
}

TEST(SimLimb, BodiesAgreeWithForwardKinematics) {
  const LimbConfig limb;
  std::mt19937_64 rng(11);
  double worst = 0;
  for (double mass : {0.0, 7.0}) {
    SimLimb sim = MakeLimb(mass);
    for (int n = 0; n < 30; ++n) {
      sim.Reset(RandomFreePose(rng, limb));
      // Moving as well as holding: the chain must not stretch in either.
      sim.Command(JointVector(0.5, -0.5, 0.5));
      for (int k = 0; k < 3; ++k) sim.Advance();
      const auto bodies = sim.BodyPositionsForTest();
      const JointPositions fk = ForwardKinematics(limb, sim.state().q_rad);
      for (int i = 0; i <= kNumJoints; ++i) {
        worst = std::max(worst, (bodies[i] - fk[i]).norm());
        EXPECT_LT((bodies[i] - fk[i]).norm(), 1e-4) << "point " << i << " load " << mass;
        EXPECT_LT((sim.state().p_W_m[i] - fk[i]).norm(), 1e-12);
      }
    }
  }
  std::cout << "[ fk ] worst |Box2D body - FK(q)| = " << worst * 1e3 << " mm over 60 poses\n";
}

}  // namespace
}  // namespace sim2d
