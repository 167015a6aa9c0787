#include "sim2d/ik_controller.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "sim2d/kinematics.h"

#include "tests/sim2d/fake_limb.h"
#include "tests/sim2d/plants.h"

namespace sim2d {
namespace {

using testing::FakeLimb;

LimbConfig FastLimb() {
  LimbConfig limb;
  limb.velocity_limit_rad_s = 20.0;
  return limb;
}

struct Rollout {
  bool completed = false;
  FailCause cause = FailCause::kNone;
  int steps = 0;
  double rms_path_err_m = 0.0;
  double mean_torque_diff_nm = 0.0;
};

/// `cycles` cycles from Reset under the controller; the figures are those of the last cycle.
Rollout RunCycle(TrackingEnv& env, IkController& ik, int cycles = 1, int max_steps = 5000,
                 bool reference = false) {
  env.Reset();
  ik.Reset(env);
  Rollout out;
  double se = 0.0, td = 0.0;
  StepResult r;
  for (int c = 0; c < cycles; ++c) {
    if (c > 0) {
      if (!r.info.cycle_completed) break;
      env.ContinueNextCycle();
      ik.Reset(env);
    }
    r = StepResult{};
    out.steps = 0;
    se = td = 0.0;
    while (!r.done() && out.steps < max_steps) {
      r = reference ? env.StepReference(ik.Reference(env)) : env.StepCommand(ik.Command(env));
      se += r.info.path_err_m * r.info.path_err_m;
      td += r.info.torque_diff_nm;
      ++out.steps;
    }
  }
  out.completed = r.info.cycle_completed;
  out.cause = r.info.fail_cause;
  out.rms_path_err_m = std::sqrt(se / out.steps);
  out.mean_torque_diff_nm = td / out.steps;
  return out;
}

TEST(IkControllerTest, OneStepCutsTheErrorByTheFirstOrderAmount) {
  const LimbConfig limb = FastLimb();
  const TerrainConfig terrain;
  FakeLimb fake(limb, terrain);
  const TaskConfig task;
  TrackingEnv env(fake, limb, terrain, task, 1);
  IkConfig c;
  c.damping_m = 0.0;
  c.max_speed_rad_s = 20.0;
  c.kp_per_s = 20.0;
  IkController ik(limb, LoadConfig{}, terrain.gravity_m_s2, MotorConfig{}, task.actions, c);
  env.Reset();
  ik.Reset(env);
  const Eigen::Vector2d target = env.target().p_W_m;
  const Eigen::Vector2d e0 = target - fake.state().endpoint_W_m();
  const JointVector qd = ik.Command(env);
  EXPECT_LT(qd.cwiseAbs().maxCoeff(), 20.0);  // not clamped
  env.StepCommand(qd);
  const Eigen::Vector2d e1 = target - fake.state().endpoint_W_m();
  // e1 = (1 − kp·dt)·e0 to first order; the rest is second order in the 10 mrad joint step.
  EXPECT_LT((e1 - (1.0 - 20.0 * 0.01) * e0).norm(), 0.01 * e0.norm());
  EXPECT_NEAR(e1.norm() / e0.norm(), 0.8, 0.01);

  // Damping shortens the step.
  IkConfig damped = c;
  damped.damping_m = 0.05;
  const IkController ik_damped(limb, LoadConfig{}, terrain.gravity_m_s2, MotorConfig{},
                               task.actions, damped);
  const JointVector q = fake.state().q_rad;
  const Eigen::Vector2d v_exact = EndpointJacobian(limb, q) * ik.ResolvedRate(q, target, {0, 0});
  const Eigen::Vector2d v_damped =
      EndpointJacobian(limb, q) * ik_damped.ResolvedRate(q, target, {0, 0});
  EXPECT_LT(v_damped.norm(), v_exact.norm());
  EXPECT_GT(v_damped.dot(v_exact), 0.0);
}

TEST(IkControllerTest, NullSpaceStepKeepsTheEndpointAndLowersTheCost) {
  const LimbConfig limb;
  LoadConfig load;
  load.mass_kg = 3.0;
  IkConfig c;
  c.null_space_gain = 0.5;
  const IkController ik(limb, load, 9.81, MotorConfig{}, ActionConfig{}, c);
  for (const JointVector& q :
       {JointVector(0.47, -1.30, 0.50), JointVector(0.2, -0.6, 0.3), JointVector(0.8, -1.6, 0.2)}) {
    const JointVector qd = ik.NullSpaceRate(q);
    ASSERT_GT(qd.norm(), 1e-3);
    EXPECT_LT((EndpointJacobian(limb, q) * qd).norm(), 1e-13 * qd.norm() + 1e-15);
    const double c0 = ik.StaticCost(q);
    const double c1 = ik.StaticCost(q + 1e-3 * qd);
    EXPECT_LT(c1, c0);
    // First order: dc = ∇c · q̇ · ε = −α·|N∇c|² · ε.
    const JointVector g = ik.StaticCostGradient(q);
    EXPECT_NEAR(c1 - c0, 1e-3 * g.dot(qd), 1e-3 * std::abs(g.dot(qd)) * 0.05);
    // The endpoint does not move, to second order.
    const Eigen::Vector2d dp =
        ForwardKinematics(limb, q + 1e-3 * qd)[3] - ForwardKinematics(limb, q)[3];
    EXPECT_LT(dp.norm(), 1e-5);
  }
  // The gradient is that of the statics: compare a direction with a wider difference.
  const JointVector q(0.3, -0.9, 0.4);
  const JointVector u = JointVector(1, 2, -1).normalized();
  const double fd = (ik.StaticCost(q + 1e-4 * u) - ik.StaticCost(q - 1e-4 * u)) / 2e-4;
  EXPECT_NEAR(ik.StaticCostGradient(q).dot(u), fd, 1e-5);
}

TEST(IkControllerTest, LimitKeepsDirectionAndQuantises) {
  IkConfig c;
  c.max_speed_rad_s = 0.5;
  const IkController ik(LimbConfig{}, LoadConfig{}, 9.81, MotorConfig{}, ActionConfig{}, c);
  const JointVector out = ik.Limit(JointVector(2.0, -1.0, 0.5));
  EXPECT_DOUBLE_EQ(out.cwiseAbs().maxCoeff(), 0.5);
  EXPECT_NEAR(out.normalized().dot(JointVector(2.0, -1.0, 0.5).normalized()), 1.0, 1e-15);
  EXPECT_EQ(ik.Limit(JointVector(0.1, -0.2, 0.3)), JointVector(0.1, -0.2, 0.3));
  c.quantize = true;
  const IkController q(LimbConfig{}, LoadConfig{}, 9.81, MotorConfig{}, ActionConfig{}, c);
  EXPECT_EQ(q.Limit(JointVector(0.1, -0.3, 0.45)), JointVector(0.0, -0.5, 0.5));
  c.mode = "spline";
  try {
    IkController bad(LimbConfig{}, LoadConfig{}, 9.81, MotorConfig{}, ActionConfig{}, c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ik.mode"), std::string::npos);
  }
}

TEST(IkControllerTest, TracksACycleOnTheFakeLimbInBothModes) {
  const LimbConfig limb;
  const TerrainConfig terrain;
  FakeLimb fake(limb, terrain);
  const TaskConfig task;
  TrackingEnv env(fake, limb, terrain, task, 1);
  for (const char* mode : {"points", "track"}) {
    IkConfig c;
    c.mode = mode;
    IkController ik(limb, LoadConfig{}, terrain.gravity_m_s2, MotorConfig{}, task.actions, c);
    const Rollout r = RunCycle(env, ik);
    EXPECT_TRUE(r.completed) << mode << " " << ToString(r.cause);
    EXPECT_LT(r.rms_path_err_m, 0.001) << mode;
  }
  // Track mode takes about the path length over the reference speed.
  IkConfig c;
  c.mode = "track";
  IkController ik(limb, LoadConfig{}, terrain.gravity_m_s2, MotorConfig{}, task.actions, c);
  const Rollout r = RunCycle(env, ik);
  const double expected_steps = env.path().length() / c.path_speed_m_s / 0.01;
  EXPECT_NEAR(r.steps, expected_steps, 0.05 * expected_steps);
}

// The feed-forward torque by hand, on the straight limb held horizontal (q1 = 90°): its statics,
// the whole limb's inertia about the hip, and the hip's friction.
TEST(IkControllerTest, FeedForwardTorqueIsTheModelsInverseDynamicsByHand) {
  const LimbConfig limb;
  LoadConfig load;
  load.mass_kg = 3.0;
  const MotorConfig motor;
  const double g = 9.81;
  const IkController ik(limb, load, g, motor, ActionConfig{}, IkConfig{});
  const JointVector q(std::numbers::pi / 2, 0, 0);
  const auto& L = limb.link_length_m;
  const auto& m = limb.link_mass_kg;
  const double M = load.mass_kg;
  // Each joint holds the links below it (uniform rods) and the payload at the endpoint.
  const JointVector statics =
      g * JointVector(m[0] * L[0] / 2 + m[1] * (L[0] + L[1] / 2) + m[2] * (L[0] + L[1] + L[2] / 2) +
                          M * (L[0] + L[1] + L[2]),
                      m[1] * L[1] / 2 + m[2] * (L[1] + L[2] / 2) + M * (L[1] + L[2]),
                      m[2] * L[2] / 2 + M * L[2]);
  EXPECT_LT((ik.FeedForwardTorque(q, JointVector::Zero(), JointVector::Zero()) - statics).norm(),
            1e-9);

  const IkController weightless(limb, load, 0.0, motor, ActionConfig{}, IkConfig{});
  // 1 rad/s² at the hip of the straight limb: Σ (mL²/12 + m·d²) + M·(ΣL)² + the rotor.
  const double d1 = L[0] / 2, d2 = L[0] + L[1] / 2, d3 = L[0] + L[1] + L[2] / 2;
  const double inertia = m[0] * (L[0] * L[0] / 12 + d1 * d1) + m[1] * (L[1] * L[1] / 12 + d2 * d2) +
                         m[2] * (L[2] * L[2] / 12 + d3 * d3) +
                         M * (L[0] + L[1] + L[2]) * (L[0] + L[1] + L[2]) + motor.armature_kg_m2[0];
  EXPECT_NEAR(weightless.FeedForwardTorque(q, JointVector::Zero(), JointVector(1, 0, 0))[0],
              inertia, 1e-9);
  // Turning at 0.1 rad/s: Coulomb c·tanh(ω/ε) and viscous β·ω; the straight limb's centripetal
  // forces pass through the joints.
  const JointVector turning =
      weightless.FeedForwardTorque(q, JointVector(0.1, 0, 0), JointVector::Zero());
  EXPECT_NEAR(turning[0],
              motor.coulomb_friction_nm[0] * std::tanh(0.1 / motor.friction_smoothing_rad_s) +
                  motor.viscous_friction_nm_s_per_rad[0] * 0.1,
              1e-9);
  EXPECT_NEAR(turning[1], 0.0, 1e-9);
  EXPECT_NEAR(turning[2], 0.0, 1e-9);
}

// The whole command: the joint reference led by its speed, that speed (which moves the endpoint
// along the path at the reference's speed), the inverse-dynamics torque of the step (its q̈ the
// rate's change, filtered), and the integral of the lag the readings show.
TEST(IkControllerTest, ReferenceCarriesPositionSpeedAndTheInverseDynamicsTorque) {
  const LimbConfig limb;
  const TerrainConfig terrain;
  LoadConfig load;
  load.mass_kg = 3.0;
  FakeLimb fake(limb, terrain, load);
  const TaskConfig task;
  TrackingEnv env(fake, limb, terrain, task, 1);
  IkConfig c;
  c.mode = "track";
  const MotorConfig motor;
  IkController ik(limb, load, terrain.gravity_m_s2, motor, task.actions, c);
  env.Reset();
  ik.Reset(env);
  const double dt = env.control_period_s();
  const JointVector q0 = fake.state().q_rad;
  const JointReference r1 = ik.Reference(env);
  EXPECT_EQ(r1.q_rad, q0 + c.reference_lead_s * r1.omega_rad_s);
  // The endpoint stands on the path's start, so the rate is the feed-forward's, 5 cm/s along it.
  const Eigen::Vector2d v = EndpointJacobian(limb, q0) * r1.omega_rad_s;
  EXPECT_NEAR((v - c.path_speed_m_s * env.path().TangentAt(0)).norm(), 0.0,
              0.01 * c.path_speed_m_s);
  // From rest the rate's change is q̇ / Δt, and q̈ that through the first-order filter.
  const double a = dt / (c.accel_filter_s + dt);
  const JointVector qdd1 = a * r1.omega_rad_s / dt;
  EXPECT_LT((r1.tau_ff_nm - ik.FeedForwardTorque(r1.q_rad, r1.omega_rad_s, qdd1)).norm(), 1e-12);
  ASSERT_TRUE(ik.joint_reference_rad().has_value());
  EXPECT_LT((*ik.joint_reference_rad() - (q0 + dt * r1.omega_rad_s)).norm(), 1e-15);

  // The fake limb follows the reference's speed exactly: no lag, no integral.
  env.StepReference(r1);
  const JointVector q1 = *ik.joint_reference_rad();
  const JointReference r2 = ik.Reference(env);
  EXPECT_EQ(r2.q_rad, q1 + c.reference_lead_s * r2.omega_rad_s);
  const JointVector qdd2 = qdd1 + a * ((r2.omega_rad_s - r1.omega_rad_s) / dt - qdd1);
  EXPECT_LT((r2.tau_ff_nm - ik.FeedForwardTorque(r2.q_rad, r2.omega_rad_s, qdd2)).norm(), 1e-9);

  // Asked again without a step, the limb lags the reference by Δt·q̇: τ_I = Δt·λ·kp·lag.
  const JointVector lag = *ik.joint_reference_rad() - fake.state().measured.q_rad;
  const JointReference r3 = ik.Reference(env);
  const JointVector qdd3 = qdd2 + a * ((r3.omega_rad_s - r2.omega_rad_s) / dt - qdd2);
  const JointVector kp = Eigen::Map<const JointVector>(motor.kp_nm_per_rad.data());
  const JointVector integral = dt * c.integral_per_s * kp.cwiseProduct(lag);
  ASSERT_GT(integral.norm(), 1e-5);
  EXPECT_LT((r3.tau_ff_nm - ik.FeedForwardTorque(r3.q_rad, r3.omega_rad_s, qdd3) - integral).norm(),
            1e-9);
}

// The task on each plant (tests/sim2d/plants.h): Box2D and the test plant.
class IkOnPlantTest : public ::testing::TestWithParam<testing::PlantMaker> {};

TEST_P(IkOnPlantTest, TracksAndNullSpaceBalancesTorque) {
  const LimbConfig limb;
  const TerrainConfig terrain;
  LoadConfig load;
  load.mass_kg = 3.0;
  const std::unique_ptr<Plant> plant = GetParam()(SimConfig{}, limb, load, terrain, MotorConfig{});
  const TaskConfig task;
  TrackingEnv env(*plant, limb, terrain, task, 1);
  IkConfig c;
  c.mode = "track";
  IkController plain(limb, load, terrain.gravity_m_s2, MotorConfig{}, task.actions, c);
  // The third cycle: the balancing needs a cycle or two to move the posture away from home.
  const Rollout a = RunCycle(env, plain, 3);
  ASSERT_TRUE(a.completed) << ToString(a.cause);
  // The bound is the quick start's accuracy target. Measured on the AK80-9 model: 0.73 mm plain,
  // 0.68 mm balanced (the speed lags its command by friction/kd until the integral catches up).
  EXPECT_LT(a.rms_path_err_m, 0.001);
  c.null_space_gain = 0.2;
  IkController balanced(limb, load, terrain.gravity_m_s2, MotorConfig{}, task.actions, c);
  const Rollout b = RunCycle(env, balanced, 3);
  ASSERT_TRUE(b.completed) << ToString(b.cause);
  EXPECT_LT(b.rms_path_err_m, 0.001);
  // Measured: 2.5 → 2.0 N·m in the third cycle; the null space does not cost tracking.
  EXPECT_LT(b.mean_torque_diff_nm, 0.9 * a.mean_torque_diff_nm);
}

// Issue 24's baseline: the whole motor command tracks within 0.3 mm at 3 and 7 kg, far closer
// than the speed command, and the null space still balances the torques.
TEST_P(IkOnPlantTest, TheWholeMotorCommandTracksCloserThanTheSpeedCommand) {
  const LimbConfig limb;
  const TerrainConfig terrain;
  for (const double mass_kg : {3.0, 7.0}) {
    LoadConfig load;
    load.mass_kg = mass_kg;
    const MotorConfig motor;
    const std::unique_ptr<Plant> plant = GetParam()(SimConfig{}, limb, load, terrain, motor);
    const TaskConfig task;
    TrackingEnv env(*plant, limb, terrain, task, 1);
    IkConfig c;
    c.mode = "track";
    c.null_space_gain = 0.2;
    IkController speed(limb, load, terrain.gravity_m_s2, motor, task.actions, c);
    const Rollout by_speed = RunCycle(env, speed, 3);
    IkController whole(limb, load, terrain.gravity_m_s2, motor, task.actions, c);
    const Rollout by_reference = RunCycle(env, whole, 3, 5000, /*reference=*/true);
    ASSERT_TRUE(by_reference.completed) << mass_kg << " kg: " << ToString(by_reference.cause);
    std::printf("[ik %.0f kg] rms %.3f mm by speed, %.3f mm by the whole command\n", mass_kg,
                by_speed.rms_path_err_m * 1e3, by_reference.rms_path_err_m * 1e3);
    EXPECT_LT(by_reference.rms_path_err_m, 0.3e-3) << mass_kg << " kg";
    EXPECT_LT(by_reference.rms_path_err_m, 0.5 * by_speed.rms_path_err_m) << mass_kg << " kg";
    c.null_space_gain = 0.0;
    IkController unbalanced(limb, load, terrain.gravity_m_s2, motor, task.actions, c);
    const Rollout plain = RunCycle(env, unbalanced, 3, 5000, /*reference=*/true);
    EXPECT_LT(by_reference.mean_torque_diff_nm, 0.8 * plain.mean_torque_diff_nm) << mass_kg;
  }
}

INSTANTIATE_TEST_SUITE_P(Plants, IkOnPlantTest, ::testing::ValuesIn(testing::AllPlants()),
                         testing::PlantName);

}  // namespace
}  // namespace sim2d
