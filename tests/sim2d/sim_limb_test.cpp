// The Box2D limb: its bodies, motors, contacts and determinism, checked against the reference
// mechanics of kinematics.h / dynamics.h.
#include "sim2d/sim_limb.h"

#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/LU>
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

// Held poses: the motor torques equal the analytic statics. With the bias feed-forward off the
// servo holds each pose by position error alone, so the torques come from Box2D's gravity on the
// bodies.
TEST(SimLimb, HeldPoseTorquesEqualStatics) {
  const LimbConfig limb;
  std::mt19937_64 rng(21);
  for (bool feedforward : {false, true}) {
    for (double mass : {0.0, 3.0, 7.0}) {
      for (const char* mode : {"fused", "force"}) {
        if (mass == 0.0 && std::string(mode) == "force") continue;
        SimConfig cfg;
        cfg.actuator.bias_feedforward = feedforward;
        SimLimb sim = MakeLimb(mass, mode, cfg);
        double worst_rel = 0, worst_abs = 0;
        int poses = 0;
        while (poses < 20) {
          const JointVector q = RandomFreePose(rng, limb);
          if (StaticTorques(limb, Load(mass), 9.81, q).cwiseAbs().maxCoeff() >
              0.9 * limb.torque_limit_nm) {
            continue;  // a pose the motors cannot hold is the saturation test's business
          }
          ++poses;
          sim.Reset(q);
          // Without feed-forward the heavy chain rings down on its gains for a while first.
          for (int k = 0; k < (feedforward ? 20 : 60); ++k) sim.Advance();
          const LimbState& s = sim.state();
          ASSERT_EQ(s.interference, Interference::kNone);
          const JointVector statics = StaticTorques(limb, Load(mass, mode), 9.81, s.q_rad);
          for (int i = 0; i < kNumJoints; ++i) {
            const double err = std::abs(s.tau_nm[i] - statics[i]);
            EXPECT_LE(err, std::max(0.02 * std::abs(statics[i]), 0.05))
                << "joint " << i << " load " << mass << " " << mode << " ff " << feedforward
                << " tau " << s.tau_nm.transpose() << " statics " << statics.transpose();
            worst_abs = std::max(worst_abs, err);
            if (std::abs(statics[i]) > 0.05)
              worst_rel = std::max(worst_rel, err / std::abs(statics[i]));
          }
        }
        std::cout << "[ statics ] load " << mass << " kg " << mode << " feedforward " << feedforward
                  << ": worst |tau - statics| = " << worst_abs << " N·m, worst relative "
                  << 100 * worst_rel << " % over 20 poses\n";
      }
    }
  }
}

// Unloaded, every joint reaches its commanded speed within 2 % in one control step.
TEST(SimLimb, VelocityCommandReachedInOneStep) {
  const LimbConfig limb;
  std::mt19937_64 rng(31);
  SimLimb sim = MakeLimb(0.0);
  double worst = 0;
  const std::array<JointVector, 6> commands{
      JointVector(0.5, 0, 0),         JointVector(0, -0.5, 0),      JointVector(0, 0, 0.5),
      JointVector(0.25, -0.25, 0.25), JointVector(-0.5, 0.5, -0.5), JointVector(0.1, 0.3, -0.2)};
  for (int n = 0; n < 10; ++n) {
    const JointVector q = RandomFreePose(rng, limb, 0.08);
    for (const JointVector& cmd : commands) {
      sim.Reset(q);
      sim.Command(cmd);
      sim.Advance();
      const LimbState& s = sim.state();
      ASSERT_EQ(s.interference, Interference::kNone);
      for (int i = 0; i < kNumJoints; ++i) {
        const double err = std::abs(s.omega_rad_s[i] - cmd[i]);
        const double allowed = 0.02 * (cmd[i] != 0 ? std::abs(cmd[i]) : cmd.cwiseAbs().maxCoeff());
        EXPECT_LE(err, allowed) << "joint " << i << " cmd " << cmd.transpose() << " got "
                                << s.omega_rad_s.transpose();
        if (cmd[i] != 0) worst = std::max(worst, err / std::abs(cmd[i]));
      }
      // A reversal is reached in one step too.
      sim.Command(-cmd);
      sim.Advance();
      for (int i = 0; i < kNumJoints; ++i) {
        if (cmd[i] == 0) continue;
        EXPECT_LE(std::abs(sim.state().omega_rad_s[i] + cmd[i]), 0.02 * std::abs(cmd[i]));
        worst = std::max(worst, std::abs(sim.state().omega_rad_s[i] + cmd[i]) / std::abs(cmd[i]));
      }
    }
  }
  std::cout << "[ velocity ] worst speed error after one 10 ms step (unloaded): " << 100 * worst
            << " % of the command\n";
}

TEST(SimLimb, CommandsAreClampedToTheVelocityLimit) {
  SimLimb sim = MakeLimb(0.0);
  sim.Reset(JointVector(0.9, -1.6, 0.4));
  const double limit = sim.limb_config().velocity_limit_rad_s;
  sim.Command(JointVector(0, 0, 3 * limit));
  sim.Advance();
  EXPECT_NEAR(sim.state().omega_rad_s[2], limit, 0.02 * limit);
}

// A payload the hip cannot hold: the motor applies exactly its limit and the leg falls.
TEST(SimLimb, OverloadedMotorSaturatesAtItsTorqueLimit) {
  SimConfig cfg;
  cfg.settle_steps = 0;
  SimLimb sim = MakeLimb(15.0, "fused", cfg);
  const LimbConfig& limb = sim.limb_config();
  const JointVector q(kPi / 2, 0, 0);
  ASSERT_GT(StaticTorques(limb, Load(15.0), 9.81, q)[0], limb.torque_limit_nm);
  sim.Reset(q);
  for (int k = 0; k < 5; ++k) {
    sim.Advance();
    EXPECT_DOUBLE_EQ(sim.state().tau_nm[0], limb.torque_limit_nm);
  }
  EXPECT_LT(sim.state().omega_rad_s[0], -0.1);
  EXPECT_LT(sim.state().q_rad[0], kPi / 2);
}

// Along smooth motions the motor torques are the inverse dynamics of the measured motion, and they
// change from step to step only as much as the inverse dynamics does.
struct MotionErrors {
  double rms_err_max = 0;     // worst joint's RMS |τ − ID|, N·m
  double rel_err_max = 0;     // worst joint's RMS |τ − ID| / RMS ID
  double jump_excess = -1e9;  // worst |Δτ| − |ΔID|, N·m
};

MotionErrors RunSmoothMotion(SimLimb& sim, const JointVector& q0, const JointVector& freq_hz,
                             const JointVector& phase, double speed_amp_rad_s, int steps) {
  const LimbDynamics& dyn = sim.dynamics();
  const double dt = sim.control_period_s();
  sim.Reset(q0);
  JointVector q_prev = sim.state().q_rad, w_prev = sim.state().omega_rad_s;
  JointVector tau_prev, id_prev;
  JointVector sq_err = JointVector::Zero(), sq_id = JointVector::Zero();
  MotionErrors out;
  int n = 0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    JointVector cmd;
    for (int i = 0; i < kNumJoints; ++i) {
      cmd[i] = speed_amp_rad_s * std::sin(2 * kPi * freq_hz[i] * t + phase[i]);
    }
    sim.Command(cmd);
    sim.Advance();
    const LimbState& s = sim.state();
    EXPECT_EQ(s.interference, Interference::kNone) << "motion left the free space at step " << k;
    EXPECT_FALSE(s.contacts.ground[2] || s.contacts.ramp[2]);
    // The torque is the step's mean: compare with the dynamics at the step's midpoint.
    const JointVector id = dyn.InverseDynamics(
        0.5 * (q_prev + s.q_rad), 0.5 * (w_prev + s.omega_rad_s), (s.omega_rad_s - w_prev) / dt);
    if (k >= 2) {  // skip the start from rest, where the command jumps
      sq_err += (s.tau_nm - id).cwiseAbs2();
      sq_id += id.cwiseAbs2();
      ++n;
      for (int i = 0; i < kNumJoints; ++i) {
        const double excess = std::abs(s.tau_nm[i] - tau_prev[i]) - std::abs(id[i] - id_prev[i]);
        out.jump_excess = std::max(out.jump_excess, excess);
        EXPECT_LE(excess, 0.2) << "joint " << i << " step " << k;
      }
    }
    tau_prev = s.tau_nm;
    id_prev = id;
    q_prev = s.q_rad;
    w_prev = s.omega_rad_s;
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const double rms_err = std::sqrt(sq_err[i] / n), rms_id = std::sqrt(sq_id[i] / n);
    EXPECT_LE(rms_err, std::max(0.05 * rms_id, 0.1)) << "joint " << i;
    out.rms_err_max = std::max(out.rms_err_max, rms_err);
    out.rel_err_max = std::max(out.rel_err_max, rms_err / rms_id);
  }
  return out;
}

TEST(SimLimb, MotorTorquesEqualInverseDynamicsAlongSmoothMotions) {
  const LimbConfig limb;
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> freq(0.5, 2.0), phase(0, 2 * kPi);
  struct Case {
    double mass_kg;
    const char* mode;
    bool feedforward;
  };
  // Without the feed-forward the torques are pure feedback: the agreement is Box2D's, not the
  // model's.
  const Case cases[] = {{0.0, "fused", true}, {3.0, "fused", true}, {3.0, "force", true},
                        {7.0, "fused", true}, {7.0, "force", true}, {7.0, "fused", false}};
  for (const Case& c : cases) {
    {
      const double mass = c.mass_kg;
      const char* mode = c.mode;
      SimConfig cfg;
      cfg.actuator.bias_feedforward = c.feedforward;
      SimLimb sim = MakeLimb(mass, mode, cfg);
      MotionErrors worst;
      for (int trial = 0; trial < 3; ++trial) {
        JointVector f, ph;
        for (int i = 0; i < kNumJoints; ++i) {
          f[i] = freq(rng);
          ph[i] = phase(rng);
        }
        // 0.5 rad/s amplitudes move each joint by at most ±0.16 rad from a pose with 0.12 m
        // clearance.
        const JointVector q0 = RandomFreePose(rng, limb, 0.12);
        const MotionErrors e = RunSmoothMotion(sim, q0, f, ph, 0.5, 200);
        worst.rms_err_max = std::max(worst.rms_err_max, e.rms_err_max);
        worst.rel_err_max = std::max(worst.rel_err_max, e.rel_err_max);
        worst.jump_excess = std::max(worst.jump_excess, e.jump_excess);
      }
      std::cout << "[ dynamics ] load " << mass << " kg " << mode << " feedforward "
                << c.feedforward << ": worst RMS |tau - ID| = " << worst.rms_err_max << " N·m ("
                << 100 * worst.rel_err_max
                << " % of RMS ID), worst |dtau| - |dID| = " << worst.jump_excess << " N·m\n";
    }
  }
}

// Drives the limb with `command` until the interference flag rises or `max_steps` pass.
LimbState DriveUntilInterference(SimLimb& sim, const JointVector& command, int max_steps) {
  sim.Command(command);
  for (int k = 0; k < max_steps; ++k) {
    sim.Advance();
    if (sim.state().interference != Interference::kNone) break;
  }
  return sim.state();
}

TEST(SimLimb, FootFoldedIntoThighIsSelfContact) {
  SimLimb sim = MakeLimb();
  const LimbConfig& limb = sim.limb_config();
  // Knee folded: the ankle sits near the hip; turn the foot toward the thigh.
  const double q1 = 40 * kDeg, q2 = -160 * kDeg;
  auto gap = [&](double q3) {
    const JointPositions p = ForwardKinematics(limb, JointVector(q1, q2, q3));
    double d = SegmentDistance(p[3], p[0], p[1]);
    for (int k = 1; k < 20; ++k) {  // sample the foot segment against the thigh
      d = std::min(d, SegmentDistance(p[2] + (p[3] - p[2]) * k / 20.0, p[0], p[1]));
    }
    return d;
  };
  // Start with the foot 3 cm from the thigh, on the side where turning brings it closer.
  double q3_start = 0, direction = 0;
  for (double q3 = limb.joint_lower_deg[2] * kDeg + 0.2; q3 < limb.joint_upper_deg[2] * kDeg - 0.2;
       q3 += 0.01) {
    if (gap(q3) > 0.03 && gap(q3 + 0.01) < 0.03) {
      q3_start = q3;
      direction = 1;
      break;
    }
    if (gap(q3) < 0.03 && gap(q3 + 0.01) > 0.03) {
      q3_start = q3 + 0.01;
      direction = -1;
      break;
    }
  }
  ASSERT_NE(direction, 0) << "no pose turns the foot into the thigh";
  sim.Reset(JointVector(q1, q2, q3_start));
  ASSERT_EQ(sim.state().interference, Interference::kNone);
  const LimbState s = DriveUntilInterference(sim, JointVector(0, 0, 0.5 * direction), 100);
  EXPECT_TRUE(s.contacts.self);
  EXPECT_EQ(s.interference, Interference::kSelfContact);
}

TEST(SimLimb, ShankOnTheGroundIsInterference) {
  SimLimb sim = MakeLimb();
  // Leg straight, foot turned up: lowering the hip angle puts the ankle end of the shank on the
  // ground.
  sim.Reset(JointVector(25 * kDeg, 0, 90 * kDeg));
  ASSERT_EQ(sim.state().interference, Interference::kNone);
  const LimbState s = DriveUntilInterference(sim, JointVector(-0.5, 0, 0), 100);
  EXPECT_TRUE(s.contacts.ground[1]);
  EXPECT_EQ(s.interference, Interference::kLinkOnTerrain);
}

TEST(SimLimb, KneeOnTheGroundIsInterference) {
  // A low hip lets the knee itself reach the ground: leg folded back, foot up and back, the knee is
  // the lowest point, and turning the hip clockwise puts it down.
  LimbConfig low_hip;
  low_hip.hip_height_m = 0.15;
  SimLimb sim(SimConfig{}, low_hip, LoadConfig{}, TerrainConfig{});
  const JointVector q(70 * kDeg, -162 * kDeg, -45 * kDeg);
  const JointPositions p = ForwardKinematics(low_hip, q);
  ASSERT_LT(p[1].y(), std::min({p[0].y(), p[2].y(), p[3].y()}));
  sim.Reset(q);
  ASSERT_EQ(sim.state().interference, Interference::kNone);
  const LimbState s = DriveUntilInterference(sim, JointVector(-0.5, 0, 0), 100);
  EXPECT_TRUE(s.contacts.ground[0] || s.contacts.ground[1]);
  EXPECT_FALSE(s.contacts.ground[2]);
  EXPECT_EQ(s.interference, Interference::kLinkOnTerrain);
}

TEST(SimLimb, JointAtItsLimitIsInterference) {
  SimLimb sim = MakeLimb();
  sim.Reset(JointVector(60 * kDeg, -10 * kDeg, 0));
  ASSERT_EQ(sim.state().interference, Interference::kNone);
  const LimbState s = DriveUntilInterference(sim, JointVector(0, 0.5, 0), 100);
  EXPECT_TRUE(s.at_limit[1]);
  EXPECT_FALSE(s.at_limit[0] || s.at_limit[2]);
  EXPECT_EQ(s.interference, Interference::kJointLimit);
  EXPECT_NEAR(s.q_rad[1], sim.limb_config().joint_upper_deg[1] * kDeg,
              sim.sim_config().limit_tolerance_deg * kDeg);
}

// Joint speeds that move the endpoint at v_W (m/s) with the foot's angle held.
JointVector EndpointVelocityCommand(const LimbConfig& limb, const JointVector& q,
                                    const Eigen::Vector2d& v_W) {
  Eigen::Matrix3d jacobian;
  jacobian.topRows<2>() = EndpointJacobian(limb, q);
  jacobian.row(2) = Eigen::RowVector3d(1, 1, 1);  // θ3 = q1 + q2 + q3
  return jacobian.lu().solve(Eigen::Vector3d(v_W.x(), v_W.y(), 0));
}

// Inverse kinematics for an endpoint at (x, y) with the foot vertical, knee forward.
JointVector FootDownPose(const LimbConfig& limb, double x, double y) {
  const Eigen::Vector2d ankle(x, y + limb.link_length_m[2]);
  const Eigen::Vector2d d = ankle - Eigen::Vector2d(0, limb.hip_height_m);
  const double l1 = limb.link_length_m[0], l2 = limb.link_length_m[1];
  const double c2 = (d.squaredNorm() - l1 * l1 - l2 * l2) / (2 * l1 * l2);
  const double q2 = -std::acos(c2);
  // θ1 from straight down: atan2 of the ankle direction, plus the knee's offset.
  const double phi = std::atan2(d.x(), -d.y());
  const double q1 = phi - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
  return JointVector(q1, q2, -(q1 + q2));
}

// Pushes the endpoint straight down for `steps` control steps.
void PressDown(SimLimb& sim, int steps) {
  for (int k = 0; k < steps; ++k) {
    sim.Command(
        EndpointVelocityCommand(sim.limb_config(), sim.state().q_rad, Eigen::Vector2d(0, -0.05)));
    sim.Advance();
  }
}

TEST(SimLimb, FootOnTheGroundIsNotInterference) {
  SimLimb sim = MakeLimb(3.0);
  sim.Reset(FootDownPose(sim.limb_config(), 0.0, 0.03));
  ASSERT_FALSE(sim.state().contacts.ground[2]);
  PressDown(sim, 60);  // 3 cm of travel asked for, 2.6 cm possible
  const LimbState& s = sim.state();
  EXPECT_TRUE(s.contacts.ground[2]);
  EXPECT_FALSE(s.contacts.ground[0] || s.contacts.ground[1]);
  EXPECT_EQ(s.interference, Interference::kNone);
  EXPECT_NEAR(s.endpoint_W_m().y(), sim.contact_rest_height_m(), SimLimb::kLinearSlop_m);
  std::cout << "[ ground ] foot pressed on the ground stops with its endpoint at "
            << s.endpoint_W_m().y() * 1e3 << " mm (terrain skin "
            << sim.sim_config().terrain_skin_m * 1e3 << " mm)\n";
}

TEST(SimLimb, FootPressedOntoTheRampStopsAtItsSurface) {
  SimLimb sim = MakeLimb(7.0);
  const TerrainConfig& terrain = sim.terrain_config();
  // The ramp's flat top spans x = 0 (the ramp is placed after the reset: no rebuild either way).
  sim.Reset(FootDownPose(sim.limb_config(), 0.0, terrain.ramp_height_m + 0.03));
  sim.PlaceRamp(RampPlacement{-0.5 * terrain.ramp_base_m});
  PressDown(sim, 80);
  const LimbState& s = sim.state();
  EXPECT_TRUE(s.contacts.ramp[2]);
  EXPECT_FALSE(s.contacts.ground[2]);
  EXPECT_EQ(s.interference, Interference::kNone);  // the task decides what a foot on the ramp means
  const double tip_y = s.endpoint_W_m().y();
  EXPECT_NEAR(tip_y, terrain.ramp_height_m, SimLimb::kLinearSlop_m);
  std::cout << "[ ramp ] foot tip stops " << (tip_y - terrain.ramp_height_m) * 1e3
            << " mm from the ramp's top surface (slop " << SimLimb::kLinearSlop_m * 1e3 << " mm)\n";
  // Removed, the ramp no longer holds the foot up; placed elsewhere, it is not under the foot.
  sim.PlaceRamp(std::nullopt);
  PressDown(sim, 30);
  EXPECT_FALSE(sim.state().contacts.ramp[2]);
  EXPECT_LT(sim.state().endpoint_W_m().y(), terrain.ramp_height_m);
  sim.PlaceRamp(RampPlacement{0.2});
  sim.Advance();
  EXPECT_FALSE(sim.state().contacts.ramp[2]);
  ASSERT_TRUE(sim.ramp().has_value());
  EXPECT_EQ(sim.ramp()->x0_m, 0.2);
}

// Same seed, same commands: bit-identical states, for two limbs and for one limb run twice.
TEST(SimLimb, DeterministicUnderRandomCommands) {
  auto run = [](SimLimb& sim, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> level(-1, 1);
    const JointVector home = FootDownPose(sim.limb_config(), 0.0, 0.06);
    sim.Reset(home);
    sim.PlaceRamp(RampPlacement{0.02});
    std::vector<LimbState> trace;
    for (int k = 0; k < 1000; ++k) {
      sim.Command(0.5 * JointVector(level(rng), level(rng), level(rng)));
      sim.Advance();
      trace.push_back(sim.state());
      if (sim.state().interference != Interference::kNone || k % 250 == 249) sim.Reset(home);
    }
    return trace;
  };
  // Re-posing instead of rebuilding keeps Box2D's history, but two limbs still agree bit for bit.
  {
    SimConfig repose;
    repose.reset_rebuilds_world = false;
    SimLimb a = MakeLimb(3.0, "fused", repose), b = MakeLimb(3.0, "fused", repose);
    const std::vector<LimbState> ta = run(a, 7), tb = run(b, 7);
    for (size_t k = 0; k < ta.size(); ++k) {
      ASSERT_EQ(std::memcmp(ta[k].q_rad.data(), tb[k].q_rad.data(), sizeof(double) * 3), 0) << k;
      ASSERT_EQ(std::memcmp(ta[k].tau_nm.data(), tb[k].tau_nm.data(), sizeof(double) * 3), 0);
    }
  }
  SimLimb a = MakeLimb(3.0), b = MakeLimb(3.0);
  const std::vector<LimbState> ta = run(a, 7), tb = run(b, 7);
  int resets = 0;
  for (size_t k = 0; k < ta.size(); ++k) {
    ASSERT_EQ(std::memcmp(ta[k].q_rad.data(), tb[k].q_rad.data(), sizeof(double) * 3), 0) << k;
    ASSERT_EQ(std::memcmp(ta[k].omega_rad_s.data(), tb[k].omega_rad_s.data(), sizeof(double) * 3),
              0);
    ASSERT_EQ(std::memcmp(ta[k].tau_nm.data(), tb[k].tau_nm.data(), sizeof(double) * 3), 0);
    ASSERT_EQ(ta[k].t_s, tb[k].t_s);
    ASSERT_EQ(ta[k].interference, tb[k].interference);
    ASSERT_EQ(ta[k].contacts.ground, tb[k].contacts.ground);
    resets += ta[k].interference != Interference::kNone || k % 250 == 249;
  }
  std::cout << "[ determinism ] 1000 random steps, " << resets << " resets: bit-identical\n";
  // Reset builds a fresh world: the same limb replays its own run bit for bit.
  const std::vector<LimbState> ta2 = run(a, 7);
  for (size_t k = 0; k < ta.size(); ++k) {
    ASSERT_EQ(std::memcmp(ta[k].q_rad.data(), ta2[k].q_rad.data(), sizeof(double) * 3), 0) << k;
    ASSERT_EQ(std::memcmp(ta[k].tau_nm.data(), ta2[k].tau_nm.data(), sizeof(double) * 3), 0) << k;
  }
  // A different seed gives a different run (the comparison above can fail).
  const std::vector<LimbState> tc = run(b, 8);
  EXPECT_NE(std::memcmp(ta.back().q_rad.data(), tc.back().q_rad.data(), sizeof(double) * 3), 0);
}

void ExpectRejected(const LimbConfig& limb, const std::string& field) {
  try {
    SimLimb sim(SimConfig{}, limb, LoadConfig{}, TerrainConfig{});
    ADD_FAILURE() << field << " was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(SimLimb, InvalidConfigsAreRejectedNamingTheField) {
  LimbConfig negative_length;
  negative_length.link_length_m[1] = -0.2;
  ExpectRejected(negative_length, "limb.link_length_m[1]");
  LimbConfig zero_mass;
  zero_mass.link_mass_kg[2] = 0.0;
  ExpectRejected(zero_mass, "limb.link_mass_kg[2]");
  LimbConfig limits_reversed;
  limits_reversed.joint_lower_deg[0] = 30;
  limits_reversed.joint_upper_deg[0] = -30;
  ExpectRejected(limits_reversed, "limb.joint_lower_deg[0]");

  SimConfig no_substeps;
  no_substeps.substeps = 0;
  EXPECT_THROW(SimLimb(no_substeps, LimbConfig{}, LoadConfig{}, TerrainConfig{}),
               std::invalid_argument);
  SimConfig bad_gain;
  bad_gain.actuator.kd_nm_s_per_rad[2] = -1;
  try {
    SimLimb sim(bad_gain, LimbConfig{}, LoadConfig{}, TerrainConfig{});
    ADD_FAILURE() << "negative kd accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sim.actuator.kd_nm_s_per_rad[2]"), std::string::npos);
  }
  SimLimb sim = MakeLimb();
  EXPECT_THROW(sim.Reset(JointVector(0, 10 * kDeg, 0)), std::runtime_error);  // q2 above 5°
}

// The emulator's path: a raw MIT command holds a pose with the right feed-forward and acts as a
// spring-damper without it.
TEST(SimLimb, ImpedanceCommandsFollowTheMitLaw) {
  SimLimb sim = MakeLimb(3.0);
  const JointVector q = FootDownPose(sim.limb_config(), 0.05, 0.1);
  sim.Reset(q);
  const JointVector g = StaticTorques(sim.limb_config(), Load(3.0), 9.81, q);
  for (int i = 0; i < kNumJoints; ++i) {
    sim.SetImpedance(i, ImpedanceCommand{q[i], 0.0, 50.0, 2.0, g[i]});
  }
  for (int k = 0; k < 20; ++k) sim.Advance();
  EXPECT_LT((sim.state().q_rad - q).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((sim.state().tau_nm - g).cwiseAbs().maxCoeff(), 0.01);
  // Limp (all gains and torque zero): the motors apply nothing and the leg falls.
  for (int i = 0; i < kNumJoints; ++i) sim.SetImpedance(i, ImpedanceCommand{});
  sim.Advance();
  EXPECT_EQ(sim.state().tau_nm.norm(), 0.0);
  // A pure damper at the knee with a speed reference: the reported torque is the law's value at
  // the end of each sub-step, which MitTorque reproduces at the end of the step.
  sim.Reset(q);
  for (int i = 0; i < kNumJoints; ++i) {
    sim.SetImpedance(i, ImpedanceCommand{q[i], 0.0, 200.0, 5.0, g[i]});
  }
  const ImpedanceCommand knee{0.0, 0.3, 0.0, 5.0, g[1]};
  sim.SetImpedance(1, knee);
  for (int k = 0; k < 10; ++k) sim.Advance();
  const double law = MitTorque(knee, sim.state().q_rad[1], sim.state().omega_rad_s[1],
                               sim.limb_config().torque_limit_nm);
  EXPECT_NEAR(sim.state().tau_nm[1], law, 0.05 * std::abs(law) + 0.05);
}
}  // namespace
}  // namespace sim2d
