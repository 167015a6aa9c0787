// The Box2D limb: its bodies, motors, contacts and determinism, checked against the reference
// mechanics of kinematics.h / dynamics.h.
#include "sim2d/box2d/sim_limb.h"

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

#include "tests/sim2d/motor_inverse_dynamics.h"
#include "tests/sim2d/test_wire.h"

namespace sim2d {
namespace {

using box2d::SimLimb;
using testing::MotorInverseDynamics;
using testing::TestWire;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// The wire every limb here is on: the test wire (sim2d knows no motor protocol).
std::shared_ptr<const WireModel> Wire() {
  return testing::MakeTestWire();
}

LoadConfig Load(double mass_kg, const char* mode = "fused") {
  LoadConfig load;
  load.mass_kg = mass_kg;
  load.mode = mode;
  return load;
}

SimLimb MakeLimb(double mass_kg = 0.0, const char* mode = "fused", SimConfig sim = {},
                 MotorConfig motor = {}) {
  return SimLimb(sim, LimbConfig{}, Load(mass_kg, mode), TerrainConfig{}, motor, Wire());
}

// A limb hung 1 m up: clear of the ground in every pose.
LimbConfig HungHigh() {
  LimbConfig limb;
  limb.hip_height_m = 1.0;
  return limb;
}

// No gravity: the motors see inertia and friction alone.
TerrainConfig NoGravity() {
  TerrainConfig terrain;
  terrain.gravity_m_s2 = 0.0;
  return terrain;
}

// Control steps of period_s in `substeps` sub-steps, without settling after a reset.
SimConfig Stepping(double period_s, int substeps) {
  SimConfig sim;
  sim.control_period_s = period_s;
  sim.substeps = substeps;
  sim.settle_steps = 0;
  return sim;
}

// Smallest distance from point p to segment ab.
double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

JointVector limb_lower(const LimbConfig& limb) {
  return Eigen::Map<const JointVector>(limb.joint_lower_deg.data()) * kDeg;
}
JointVector limb_upper(const LimbConfig& limb) {
  return Eigen::Map<const JointVector>(limb.joint_upper_deg.data()) * kDeg;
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

// Held poses: the motor torques equal the analytic statics, plus the friction and inertia of
// what creep is left. With the bias feed-forward off the joints sag until the position gain alone
// holds them (on the slow pole kp/(kd + c/ε), ~0.5 s⁻¹ at the hip), and the torques still come from
// Box2D's gravity on the bodies.
TEST(SimLimb, HeldPoseTorquesEqualStatics) {
  const LimbConfig limb;
  const MotorConfig motor;
  std::mt19937_64 rng(21);
  for (bool feedforward : {false, true}) {
    for (double mass : {0.0, 3.0, 7.0}) {
      // Without the feed-forward kp = 10 N·m/rad would let a payload fold the hip.
      if (!feedforward && mass > 0) continue;
      for (const char* mode : {"fused", "force"}) {
        if (mass == 0.0 && std::string(mode) == "force") continue;
        MotorConfig m = motor;
        m.bias_feedforward = feedforward;
        SimLimb sim = MakeLimb(mass, mode, SimConfig{}, m);
        const LimbDynamics& dyn = sim.dynamics();
        double worst_rel = 0, worst_abs = 0, worst_creep = 0;
        int poses = 0;
        while (poses < 20) {
          // With the sag, the clearance must cover ~0.2 rad of hip.
          const JointVector q = RandomFreePose(rng, limb, feedforward ? 0.05 : 0.12);
          if (StaticTorques(limb, Load(mass), 9.81, q).cwiseAbs().maxCoeff() >
              0.9 * motor.torque_limit_nm) {
            continue;  // a pose the motors cannot hold is the saturation test's business
          }
          ++poses;
          sim.Reset(q);
          for (int k = 0; k < (feedforward ? 20 : 400); ++k) sim.Advance();
          const JointVector q_prev = sim.state().q_rad, w_prev = sim.state().omega_rad_s;
          sim.Advance();
          const LimbState& s = sim.state();
          ASSERT_EQ(s.interference, Interference::kNone);
          const JointVector statics = StaticTorques(limb, Load(mass, mode), 9.81, s.q_rad);
          const JointVector expected = MotorInverseDynamics(
              dyn, sim.motor(), 0.5 * (q_prev + s.q_rad), 0.5 * (w_prev + s.omega_rad_s),
              (s.omega_rad_s - w_prev) / sim.control_period_s());
          worst_creep = std::max(worst_creep, s.omega_rad_s.cwiseAbs().maxCoeff());
          for (int i = 0; i < kNumJoints; ++i) {
            const double err = std::abs(s.tau_nm[i] - expected[i]);
            EXPECT_LE(err, std::max(0.02 * std::abs(statics[i]), 0.02))
                << "joint " << i << " load " << mass << " " << mode << " ff " << feedforward
                << " tau " << s.tau_nm.transpose() << " statics " << statics.transpose();
            worst_abs = std::max(worst_abs, err);
            if (std::abs(statics[i]) > 0.05)
              worst_rel = std::max(worst_rel, err / std::abs(statics[i]));
          }
        }
        std::cout << "[ statics ] load " << mass << " kg " << mode << " feedforward " << feedforward
                  << ": worst |tau - statics - friction| = " << worst_abs << " N·m ("
                  << 100 * worst_rel << " %), creep up to " << worst_creep << " rad/s\n";
      }
    }
  }
}

// The feed-forward is the controller model's: a payload the model misjudges leaves each joint
// displaced until its position gain makes up the difference, kp·(q_home − q) − kd·ω =
// g_true − g_model + friction (at rest; exact readings, so only the model differs).
TEST(SimLimb, FeedForwardComesFromTheModelNotThePlant) {
  const LimbConfig limb;
  MotorConfig motor;
  motor.quantize = false;
  const JointVector q_home = FootDownPose(limb, 0.05, 0.12);
  for (double model_mass : {3.0, 0.0, 4.5}) {
    LoadConfig load = Load(3.0);
    load.model_mass_kg = model_mass;
    SimLimb sim(SimConfig{}, limb, load, TerrainConfig{}, motor, Wire());
    sim.Reset(q_home);
    for (int k = 0; k < 600; ++k) sim.Advance();
    const LimbState& s = sim.state();
    ASSERT_EQ(s.interference, Interference::kNone);
    const JointVector mismatch = StaticTorques(limb, Load(3.0), 9.81, s.q_rad) -
                                 StaticTorques(limb, Load(model_mass), 9.81, s.q_rad) +
                                 FrictionTorques(motor, s.omega_rad_s);
    for (int i = 0; i < kNumJoints; ++i) {
      const double spring = motor.kp_nm_per_rad[i] * (q_home[i] - s.q_rad[i]) -
                            motor.kd_nm_s_per_rad[i] * s.omega_rad_s[i];
      EXPECT_NEAR(spring, mismatch[i], 0.02) << "model " << model_mass << " joint " << i;
    }
    const double sag = (s.q_rad - q_home).cwiseAbs().maxCoeff();
    if (model_mass == 3.0) {
      EXPECT_LT(sag, 1e-3);
    } else {
      EXPECT_GT(sag, 0.02) << "a misjudged payload must show";
    }
    std::cout << "[ model ] true 3 kg, modelled " << model_mass << " kg: held pose off by "
              << sag / kDeg << " deg\n";
  }
}

// Coulomb and viscous friction at steady speed (no gravity, one joint turning, the others held):
// the motor torque is the inverse dynamics plus c·sign(ω) + β·ω, and it changes sign with ω.
TEST(SimLimb, CoulombFrictionOpposesEveryMotion) {
  const MotorConfig motor;
  SimLimb sim(SimConfig{}, HungHigh(), LoadConfig{}, NoGravity(), motor, Wire());
  for (int joint = 0; joint < kNumJoints; ++joint) {
    for (double speed : {0.4, -0.4}) {
      sim.Reset(JointVector(0.4, -0.8, 0.2));
      JointVector cmd = JointVector::Zero();
      cmd[joint] = speed;
      JointVector q_prev, w_prev;
      for (int k = 0; k < 60; ++k) {  // the integral action removes the friction's speed lag
        q_prev = sim.state().q_rad;
        w_prev = sim.state().omega_rad_s;
        sim.Command(cmd);
        sim.Advance();
      }
      const LimbState& s = sim.state();
      ASSERT_EQ(s.interference, Interference::kNone);
      EXPECT_NEAR(s.omega_rad_s[joint], speed, 0.02);
      const JointVector w_mid = 0.5 * (w_prev + s.omega_rad_s);
      const JointVector expected =
          MotorInverseDynamics(sim.dynamics(), motor, 0.5 * (q_prev + s.q_rad), w_mid,
                               (s.omega_rad_s - w_prev) / sim.control_period_s());
      EXPECT_NEAR(s.tau_nm[joint], expected[joint], 0.01) << "joint " << joint;
      // What the motor spends is mostly friction here: 0.27 + 0.02·0.4 N·m against the motion.
      const double friction = motor.coulomb_friction_nm[joint] +
                              motor.viscous_friction_nm_s_per_rad[joint] * std::abs(speed);
      EXPECT_NEAR(std::copysign(1.0, speed) * FrictionTorques(motor, w_mid)[joint], friction, 1e-3);
      EXPECT_GT(std::copysign(1.0, speed) * s.tau_nm[joint], 0.8 * friction) << joint;
    }
  }
}

// The host's velocity law on the AK80-9 gains, unloaded: within a few steps each joint runs at
// its command less the friction's share, (coulomb + viscous·ω)/kd (0.058 rad/s at 0.5 rad/s, kd
// 5); the position term, integral action on the speed, then removes that lag at kp/kd (2–15 s⁻¹).
TEST(SimLimb, VelocityCommandIsReachedLessFrictionThenExactly) {
  const LimbConfig limb;
  const MotorConfig motor;
  std::mt19937_64 rng(31);
  SimLimb sim = MakeLimb(0.0);
  double worst_early = 0, worst_late = 0;
  const std::array<JointVector, 6> commands{
      JointVector(0.5, 0, 0),         JointVector(0, -0.5, 0),      JointVector(0, 0, 0.5),
      JointVector(0.25, -0.25, 0.25), JointVector(-0.5, 0.5, -0.5), JointVector(0.1, 0.3, -0.2)};
  for (int n = 0; n < 5; ++n) {
    // A second of motion at 0.5 rad/s: 30° from every limit, clear of the ground.
    JointVector q;
    do {
      q = RandomFreePose(rng, limb, 0.15);
    } while (((q - limb_lower(limb)).minCoeff() < 30 * kDeg) ||
             ((limb_upper(limb) - q).minCoeff() < 30 * kDeg));
    for (const JointVector& cmd : commands) {
      sim.Reset(q);
      for (int k = 1; k <= 100; ++k) {
        sim.Command(cmd);
        sim.Advance();
        ASSERT_EQ(sim.state().interference, Interference::kNone);
        for (int i = 0; i < kNumJoints; ++i) {
          const double err = std::abs(sim.state().omega_rad_s[i] - cmd[i]);
          if (k == 5) {
            const double lag = (motor.coulomb_friction_nm[i] +
                                motor.viscous_friction_nm_s_per_rad[i] * std::abs(cmd[i])) /
                               motor.kd_nm_s_per_rad[i];
            // The wire's truncation (up to one speed step) and the other joints' pull come on top.
            EXPECT_LE(err, (cmd[i] != 0 ? lag : 0.0) + 0.1 * cmd.cwiseAbs().maxCoeff())
                << "joint " << i << " cmd " << cmd.transpose();
            worst_early = std::max(worst_early, err);
          }
          if (k == 100) {
            EXPECT_LE(err, 0.02) << "joint " << i << " cmd " << cmd.transpose();
            worst_late = std::max(worst_late, err);
          }
        }
      }
    }
  }
  std::cout << "[ velocity ] unloaded, worst speed error after 5 steps " << worst_early
            << " rad/s, after 100 steps " << worst_late << " rad/s\n";
}

TEST(SimLimb, CommandsAreClampedToTheVelocityLimit) {
  SimLimb sim = MakeLimb(0.0);
  sim.Reset(JointVector(0.9, -1.6, 0.4));
  const double limit = sim.limb_config().velocity_limit_rad_s;
  for (int k = 0; k < 30; ++k) {
    sim.Command(JointVector(0, 0, 3 * limit));
    sim.Advance();
  }
  EXPECT_NEAR(sim.state().omega_rad_s[2], limit, 0.03 * limit);
}

// A payload the hip cannot hold: the motor applies exactly its limit and the leg falls.
TEST(SimLimb, OverloadedMotorSaturatesAtItsTorqueLimit) {
  SimConfig cfg;
  cfg.settle_steps = 0;
  SimLimb sim = MakeLimb(15.0, "fused", cfg);
  const LimbConfig& limb = sim.limb_config();
  const JointVector q(kPi / 2, 0, 0);
  const double limit = sim.motor().torque_limit_nm;
  ASSERT_GT(StaticTorques(limb, Load(15.0), 9.81, q)[0], limit);
  sim.Reset(q);
  for (int k = 0; k < 5; ++k) {
    sim.Advance();
    EXPECT_DOUBLE_EQ(sim.state().tau_nm[0], limit);
  }
  EXPECT_LT(sim.state().omega_rad_s[0], -0.1);
  EXPECT_LT(sim.state().q_rad[0], kPi / 2);
}

// Coulomb friction switches within ε = friction_smoothing_rad_s of zero speed: a step whose speed
// runs through that band faster than the band is wide cannot be compared from its end states.
bool FrictionSwitchesWithinStep(const MotorConfig& motor, double w_before, double w_after) {
  const double eps = motor.friction_smoothing_rad_s;
  return (w_before > 0) != (w_after > 0) ||
         (std::min(std::abs(w_before), std::abs(w_after)) < 5 * eps &&
          std::abs(w_after - w_before) > eps);
}

// Per joint: the motor torques against a reference over a motion, and their step-to-step jumps.
struct TorqueComparison {
  JointVector sq_err = JointVector::Zero();
  JointVector sq_ref = JointVector::Zero();
  Eigen::Vector3i n = Eigen::Vector3i::Zero();
  double jump_excess = -1e9;  // worst |Δτ| − |Δreference|, N·m

  void Add(int joint, double tau, double reference) {
    sq_err[joint] += (tau - reference) * (tau - reference);
    sq_ref[joint] += reference * reference;
    ++n[joint];
  }
  double rms_err(int j) const { return std::sqrt(sq_err[j] / n[j]); }
  double rms_ref(int j) const { return std::sqrt(sq_ref[j] / n[j]); }
};

// Along smooth motions the motor torques are the inverse dynamics of the measured motion, and they
// change from step to step only as much as the inverse dynamics does.
TorqueComparison RunSmoothMotion(SimLimb& sim, const JointVector& q0, const JointVector& freq_hz,
                                 const JointVector& phase, double speed_amp_rad_s, int steps) {
  const LimbDynamics& dyn = sim.dynamics();
  const MotorConfig& motor = sim.motor();
  const double dt = sim.control_period_s();
  sim.Reset(q0);
  JointVector q_prev = sim.state().q_rad, w_prev = sim.state().omega_rad_s;
  JointVector tau_prev, id_prev;
  TorqueComparison out;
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
    const JointVector id =
        MotorInverseDynamics(dyn, motor, 0.5 * (q_prev + s.q_rad), 0.5 * (w_prev + s.omega_rad_s),
                             (s.omega_rad_s - w_prev) / dt);
    if (k >= 2) {  // skip the start from rest, where the command jumps
      for (int i = 0; i < kNumJoints; ++i) {
        if (FrictionSwitchesWithinStep(motor, w_prev[i], s.omega_rad_s[i])) continue;
        out.Add(i, s.tau_nm[i], id[i]);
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
                        {7.0, "fused", true}, {7.0, "force", true}, {0.0, "fused", false}};
  for (const Case& c : cases) {
    MotorConfig motor;
    motor.bias_feedforward = c.feedforward;
    // On the soft AK80-9 gains a 7 kg payload strays from the commanded motion: a high hip keeps
    // the foot off the ground, whose contacts are the other tests' business.
    SimLimb sim(SimConfig{}, HungHigh(), Load(c.mass_kg, c.mode), TerrainConfig{}, motor, Wire());
    double worst_err = 0, worst_rel = 0, worst_jump = -1e9;
    for (int trial = 0; trial < 3; ++trial) {
      JointVector f, ph;
      for (int i = 0; i < kNumJoints; ++i) {
        f[i] = freq(rng);
        ph[i] = phase(rng);
      }
      // 0.5 rad/s amplitudes move each joint by at most ±0.16 rad from a pose with 0.12 m
      // clearance.
      const JointVector q0 = RandomFreePose(rng, limb, 0.12);
      const TorqueComparison e = RunSmoothMotion(sim, q0, f, ph, 0.5, 200);
      for (int i = 0; i < kNumJoints; ++i) {
        EXPECT_LE(e.rms_err(i), std::max(0.05 * e.rms_ref(i), 0.1)) << "joint " << i;
        worst_err = std::max(worst_err, e.rms_err(i));
        worst_rel = std::max(worst_rel, e.rms_err(i) / e.rms_ref(i));
      }
      worst_jump = std::max(worst_jump, e.jump_excess);
    }
    std::cout << "[ dynamics ] load " << c.mass_kg << " kg " << c.mode << " feedforward "
              << c.feedforward << ": worst RMS |tau - ID| = " << worst_err << " N·m ("
              << 100 * worst_rel << " % of RMS ID), worst |dtau| - |dID| = " << worst_jump
              << " N·m\n";
  }
}

// Fast, inertia-dominated motions (no gravity, unloaded, one joint at a time at 4–8 Hz) in a
// stretched and a folded pose: the motor torques match the inverse dynamics with the armature and
// the friction to 3 % of their RMS, and a reference whose link inertia (about its joint) or whose
// armature is 25 % off fails that bound.
TEST(SimLimb, FastMotionsHoldTheInverseDynamicsWithArmatureAndFriction) {
  const LimbConfig limb = HungHigh();
  // Control steps of 2 ms (the midpoint rule to 0.1 % at 8 Hz) of two sub-steps of the default
  // 1 ms. Box2D's first-order step leaves 2.6 % at 8 Hz in the folded pose, 1.1 % at 0.25 ms.
  const SimConfig sim_config = Stepping(0.002, 2);
  // Coulomb friction switches inside the band of ε = 0.02 rad/s around zero speed, where the
  // held joints stay: their step-end states cannot resolve it (the smooth motions above and
  // CoulombFrictionOpposesEveryMotion check it). The viscous part is linear and stays.
  MotorConfig motor;
  motor.coulomb_friction_nm = {0, 0, 0};
  SimLimb sim(sim_config, limb, LoadConfig{}, NoGravity(), motor, Wire());
  const LimbDynamics& dyn = sim.dynamics();
  const double dt = sim.control_period_s();

  // The references: the true one, then one per perturbation (each link's inertia about its joint
  // × 1.25, each joint's armature × 1.25). A link's rotational inertia turns with its absolute
  // angle, the sum of the joint angles above it, so an error δI adds δI·Σ_{k≤i} q̈_k to the
  // torque of every joint j ≤ i.
  constexpr int kPerturbations = 2 * kNumJoints;
  auto perturbation = [&](int p, const JointVector& accel) {
    JointVector d = JointVector::Zero();
    if (p < kNumJoints) {
      const double delta = 0.25 * dyn.links()[p].inertia_joint_kg_m2;
      const double absolute_accel = accel.head(p + 1).sum();
      for (int j = 0; j <= p; ++j) d[j] = delta * absolute_accel;
    } else {
      const int j = p - kNumJoints;
      d[j] = 0.25 * motor.armature_kg_m2[j] * accel[j];
    }
    return d;
  };

  const std::array<JointVector, 2> poses{JointVector(39.2, -78.4, 39.2) * kDeg,
                                         JointVector(30, -155, -60) * kDeg};
  TorqueComparison truth;
  std::array<TorqueComparison, kPerturbations> perturbed;
  std::array<double, kPerturbations> worst_ratio{};  // RMS error / the bound, worst case
  for (const JointVector& q0 : poses) {
    for (int joint = 0; joint < kNumJoints; ++joint) {
      for (double freq_hz : {4.0, 8.0}) {
        constexpr double kAmplitude = 0.1;  // rad
        const double w = 2 * kPi * freq_hz;
        sim.Reset(q0);
        TorqueComparison run;
        std::array<TorqueComparison, kPerturbations> run_perturbed;
        JointVector q_prev = sim.state().q_rad, w_prev = sim.state().omega_rad_s;
        const int steps = static_cast<int>(3.0 / freq_hz / dt);  // three periods
        for (int k = 0; k < steps; ++k) {
          const double t = k * dt;
          for (int i = 0; i < kNumJoints; ++i) {
            ImpedanceCommand c{q0[i], 0.0, 500.0, 5.0, 0.0};
            if (i == joint) {
              c.p_ref_rad += kAmplitude * std::sin(w * t);
              c.omega_ref_rad_s = kAmplitude * w * std::cos(w * t);
            }
            sim.SetImpedance(i, c);
          }
          sim.Advance();
          const LimbState& s = sim.state();
          ASSERT_EQ(s.interference, Interference::kNone) << "pose " << q0.transpose() / kDeg;
          const JointVector q_mid = 0.5 * (q_prev + s.q_rad);
          const JointVector w_mid = 0.5 * (w_prev + s.omega_rad_s);
          const JointVector accel = (s.omega_rad_s - w_prev) / dt;
          const JointVector id = MotorInverseDynamics(dyn, motor, q_mid, w_mid, accel);
          if (k >= 5) {  // past the start from rest
            for (int i = 0; i < kNumJoints; ++i) {
              if (FrictionSwitchesWithinStep(motor, w_prev[i], s.omega_rad_s[i])) continue;
              run.Add(i, s.tau_nm[i], id[i]);
              for (int p = 0; p < kPerturbations; ++p) {
                run_perturbed[p].Add(i, s.tau_nm[i], id[i] + perturbation(p, accel)[i]);
              }
            }
          }
          q_prev = s.q_rad;
          w_prev = s.omega_rad_s;
        }
        for (int i = 0; i < kNumJoints; ++i) {
          const double bound = std::max(0.03 * run.rms_ref(i), 5e-4);
          EXPECT_LE(run.rms_err(i), bound)
              << "joint " << i << " excited " << joint << " at " << freq_hz << " Hz, pose "
              << q0.transpose() / kDeg << ": RMS ID " << run.rms_ref(i);
          truth.sq_err[i] = std::max(truth.sq_err[i], run.rms_err(i) / bound);
          for (int p = 0; p < kPerturbations; ++p) {
            worst_ratio[p] = std::max(worst_ratio[p], run_perturbed[p].rms_err(i) / bound);
          }
        }
      }
    }
  }
  std::cout << "[ fast dynamics ] worst RMS |tau - ID| per bound (3 % of RMS ID): "
            << truth.sq_err.maxCoeff() << "\n";
  for (int p = 0; p < kPerturbations; ++p) {
    const std::string what = p < kNumJoints ? "link " + std::to_string(p + 1) + " inertia"
                                            : "armature " + std::to_string(p - kNumJoints + 1);
    EXPECT_GT(worst_ratio[p], 1.0) << what << " × 1.25 passes: the test cannot see it";
    std::cout << "[ fast dynamics ] reference with " << what
              << " × 1.25: worst RMS error per bound " << worst_ratio[p] << "\n";
  }
}

// A command acts motor.latency_s after it was sent: with one-millisecond control steps a limb
// with 3 ms of latency replays the undelayed limb's response three steps later.
TEST(SimLimb, LatencyDelaysTheCommandByItsTime) {
  const SimConfig sim_config = Stepping(0.001, 1);
  auto response = [&](double latency_s) {
    MotorConfig motor;
    motor.latency_s = latency_s;
    motor.quantize = false;
    motor.bias_feedforward = false;  // commands that do not depend on the state they answer
    SimLimb sim(sim_config, HungHigh(), LoadConfig{}, NoGravity(), motor, Wire());
    sim.Reset(JointVector(0.4, -0.8, 0.4));
    sim.Command(JointVector(0.5, -0.5, 0.5));  // held from here on
    std::vector<JointVector> omega;
    for (int k = 0; k < 40; ++k) {
      sim.Advance();
      EXPECT_EQ(sim.state().interference, Interference::kNone);
      omega.push_back(sim.state().omega_rad_s);
    }
    return omega;
  };
  const std::vector<JointVector> now = response(0.0), late = response(0.003);
  for (int k = 0; k < 3; ++k) EXPECT_LT(late[k].cwiseAbs().maxCoeff(), 1e-6) << k;
  EXPECT_GT(now[0].cwiseAbs().maxCoeff(), 0.01);
  for (int k = 0; k + 3 < 40; ++k) {
    EXPECT_LT((late[k + 3] - now[k]).cwiseAbs().maxCoeff(), 1e-5) << k;
  }
}

// What the policy observes: the wire's grid (the test wire's here; MIT's is hw's to test) and the
// configured sensor noise, reproducible from its seed; the state itself stays the truth.
TEST(SimLimb, ReadingsAreQuantisedAndNoisyAsConfigured) {
  const MotorConfig motor;
  const double p_step = TestWire::kAngleStep_rad, v_step = TestWire::kSpeedStep_rad_s;
  SimLimb sim = MakeLimb(3.0);
  sim.Reset(FootDownPose(sim.limb_config(), 0.0, 0.1));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  int off_grid = 0;
  for (int k = 0; k < 200; ++k) {
    sim.Command(JointVector(u(rng), u(rng), u(rng)));
    sim.Advance();
    const LimbState& s = sim.state();
    for (int i = 0; i < kNumJoints; ++i) {
      const double p_units = s.measured.q_rad[i] / p_step;
      const double v_units = s.measured.omega_rad_s[i] / v_step;
      off_grid += std::abs(p_units - std::round(p_units)) > 1e-2;
      off_grid += std::abs(v_units - std::round(v_units)) > 1e-3;
      // Truncation: a reading lies within one step below the truth.
      EXPECT_LE(s.measured.q_rad[i], s.q_rad[i] + 1e-6);
      EXPECT_GT(s.measured.q_rad[i], s.q_rad[i] - p_step - 1e-6);
      EXPECT_LE(s.measured.omega_rad_s[i], s.omega_rad_s[i] + 1e-5);
      EXPECT_GT(s.measured.omega_rad_s[i], s.omega_rad_s[i] - v_step - 1e-5);
    }
  }
  EXPECT_EQ(off_grid, 0);

  // Noise without the quantisation: its standard deviations are the configured ones.
  MotorConfig exact = motor;
  exact.quantize = false;
  SensorConfig sensor;
  sensor.angle_noise_rad = 1e-3;
  sensor.velocity_noise_rad_s = 0.05;
  auto noise_trace = [&](std::uint64_t seed) {
    SimLimb noisy(SimConfig{}, LimbConfig{}, Load(3.0), TerrainConfig{}, exact, Wire(), sensor);
    PlantVariation v;
    v.noise_seed = seed;
    noisy.SetVariation(v);
    noisy.Reset(FootDownPose(noisy.limb_config(), 0.0, 0.1));
    std::vector<JointVector> dq, dw;
    for (int k = 0; k < 2000; ++k) {
      noisy.Command(JointVector(0.2 * std::sin(0.01 * k), 0, 0));
      noisy.Advance();
      dq.push_back(noisy.state().measured.q_rad - noisy.state().q_rad);
      dw.push_back(noisy.state().measured.omega_rad_s - noisy.state().omega_rad_s);
    }
    return std::make_pair(dq, dw);
  };
  const auto [dq, dw] = noise_trace(9);
  JointVector var_q = JointVector::Zero(), var_w = JointVector::Zero();
  for (size_t k = 0; k < dq.size(); ++k) {
    var_q += dq[k].cwiseAbs2();
    var_w += dw[k].cwiseAbs2();
  }
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_NEAR(std::sqrt(var_q[i] / dq.size()), 1e-3, 1e-4) << i;
    EXPECT_NEAR(std::sqrt(var_w[i] / dw.size()), 0.05, 0.005) << i;
  }
  // The same seed draws the same noise; another seed, other noise.
  EXPECT_EQ(noise_trace(9).first.back(), dq.back());
  EXPECT_NE(noise_trace(10).first.back(), dq.back());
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
  SimLimb sim(SimConfig{}, low_hip, LoadConfig{}, TerrainConfig{}, MotorConfig{}, Wire());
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
              SimConfig{}.limit_tolerance_deg * kDeg);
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
  PressDown(sim, 100);  // 5 cm of travel asked for, 2.6 cm possible
  const LimbState& s = sim.state();
  EXPECT_TRUE(s.contacts.ground[2]);
  EXPECT_FALSE(s.contacts.ground[0] || s.contacts.ground[1]);
  EXPECT_EQ(s.interference, Interference::kNone);
  EXPECT_NEAR(s.endpoint_W_m().y(), sim.contact_rest_height_m(), SimLimb::kLinearSlop_m);
  std::cout << "[ ground ] foot pressed on the ground stops with its endpoint at "
            << s.endpoint_W_m().y() * 1e3 << " mm (terrain skin "
            << SimConfig{}.terrain_skin_m * 1e3 << " mm)\n";
}

TEST(SimLimb, FootPressedOntoTheRampStopsAtItsSurface) {
  SimLimb sim = MakeLimb(7.0);
  const TerrainConfig terrain{};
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
    SimLimb sim(SimConfig{}, limb, LoadConfig{}, TerrainConfig{}, MotorConfig{}, Wire());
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
  EXPECT_THROW(
      SimLimb(no_substeps, LimbConfig{}, LoadConfig{}, TerrainConfig{}, MotorConfig{}, Wire()),
      std::invalid_argument);
  MotorConfig bad_gain;
  bad_gain.kd_nm_s_per_rad[2] = -1;
  try {
    SimLimb sim(SimConfig{}, LimbConfig{}, LoadConfig{}, TerrainConfig{}, bad_gain, Wire());
    ADD_FAILURE() << "negative kd accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("motor.kd_nm_s_per_rad[2]"), std::string::npos);
  }
  SensorConfig bad_noise;
  bad_noise.velocity_noise_rad_s = -0.1;
  try {
    SimLimb sim(SimConfig{}, LimbConfig{}, LoadConfig{}, TerrainConfig{}, MotorConfig{}, Wire(),
                bad_noise);
    ADD_FAILURE() << "negative noise accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sensor.velocity_noise_rad_s"), std::string::npos);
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
  // The settled pose was held through the wire's grid (p to 3.8e-4 rad): the exact hold pulls it
  // in on the slow pole (kd + c/ε)/kp ≈ 0.3 s.
  for (int k = 0; k < 100; ++k) sim.Advance();
  EXPECT_LT((sim.state().q_rad - q).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((sim.state().tau_nm - g).cwiseAbs().maxCoeff(), 0.01);
  // Limp (all gains and torque zero): the motors apply nothing and the leg falls.
  for (int i = 0; i < kNumJoints; ++i) sim.SetImpedance(i, ImpedanceCommand{});
  sim.Advance();
  EXPECT_EQ(sim.state().tau_nm.norm(), 0.0);
  // A pure damper at the knee with a speed reference: the reported torque is the law's value at
  // the end of each sub-step (no latency, no quantising on this path).
  sim.Reset(q);
  for (int i = 0; i < kNumJoints; ++i) {
    sim.SetImpedance(i, ImpedanceCommand{q[i], 0.0, 200.0, 5.0, g[i]});
  }
  const ImpedanceCommand knee{0.0, 0.3, 0.0, 5.0, g[1]};
  sim.SetImpedance(1, knee);
  for (int k = 0; k < 10; ++k) sim.Advance();
  const double law =
      knee.kd_nm_s_per_rad * (knee.omega_ref_rad_s - sim.state().omega_rad_s[1]) + knee.tau_ff_nm;
  EXPECT_NEAR(sim.state().tau_nm[1], law, 0.05 * std::abs(law) + 0.05);
}

// A curriculum's narrowed ranges: around 1 for the scales and 0 for the additions, by hand.
TEST(RandomizeConfigTest, NarrowedAroundTheNominalPlant) {
  RandomizeConfig r;
  r.payload_scale = {0.7, 1.3};
  r.friction_scale = {0.5, 2.0};
  r.torque_scale = {1.1, 1.2};  // nominal outside the range: narrowed around its near end
  r.latency_s = {0.0, 0.02};
  r.angle_noise_rad = {1e-4, 4e-4};
  const RandomizeConfig half = r.Narrowed(0.5);
  EXPECT_DOUBLE_EQ(half.payload_scale[0], 0.85);
  EXPECT_DOUBLE_EQ(half.payload_scale[1], 1.15);
  EXPECT_DOUBLE_EQ(half.friction_scale[0], 0.75);
  EXPECT_DOUBLE_EQ(half.friction_scale[1], 1.5);
  EXPECT_DOUBLE_EQ(half.torque_scale[0], 1.1);
  EXPECT_DOUBLE_EQ(half.torque_scale[1], 1.15);
  EXPECT_DOUBLE_EQ(half.latency_s[0], 0.0);
  EXPECT_DOUBLE_EQ(half.latency_s[1], 0.01);
  EXPECT_DOUBLE_EQ(half.angle_noise_rad[0], 1e-4);
  EXPECT_DOUBLE_EQ(half.angle_noise_rad[1], 2.5e-4);
  EXPECT_EQ(half.link_mass_scale, (std::array<double, 2>{1.0, 1.0}));
  const RandomizeConfig point = r.Narrowed(0.0);
  EXPECT_EQ(point.payload_scale, (std::array<double, 2>{1.0, 1.0}));
  EXPECT_EQ(point.latency_s, (std::array<double, 2>{0.0, 0.0}));
  const RandomizeConfig full = r.Narrowed(1.0);
  EXPECT_EQ(full.friction_scale, r.friction_scale);
  EXPECT_EQ(full.angle_noise_rad, r.angle_noise_rad);
  EXPECT_NO_THROW(base::Check(half));
}

}  // namespace
}  // namespace sim2d
