#include "sim2d/tracking_env.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <random>
#include <set>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "sim2d/kinematics.h"

#include "tests/sim2d/fake_limb.h"
#include "tests/sim2d/plants.h"

namespace sim2d {
namespace {

using testing::FakeLimb;
constexpr double kPi = std::numbers::pi;

/// The joint speeds that move the endpoint by dp in one control step, to first order.
JointVector SpeedsFor(const LimbConfig& limb, const JointVector& q, const Eigen::Vector2d& dp,
                      double dt) {
  const EndpointJacobianMatrix J = EndpointJacobian(limb, q);
  const Eigen::Matrix<double, 3, 2> J_pinv = J.transpose() * (J * J.transpose()).inverse();
  return J_pinv * dp / dt;
}

/// A step that moves the endpoint (almost exactly, to first order) onto the current target.
StepResult StepToTarget(TrackingEnv& env, const LimbConfig& limb, double fraction = 1.0) {
  const LimbState& s = env.limb_state();
  const Eigen::Vector2d dp = fraction * (env.target().p_W_m - s.endpoint_W_m());
  return env.StepCommand(SpeedsFor(limb, s.q_rad, dp, env.limb().control_period_s()));
}

/// A limb fast enough to reach a 10 mm distant point in one 10 ms step (7 rad/s near home).
LimbConfig FastLimb() {
  LimbConfig limb;
  limb.velocity_limit_rad_s = 20.0;
  return limb;
}

struct Fixture {
  explicit Fixture(TaskConfig t = {}, std::uint64_t seed = 1)
      : task(t), fake(limb, terrain), env(fake, limb, terrain, task, seed) {}
  LimbConfig limb = FastLimb();
  TerrainConfig terrain;
  TaskConfig task;
  FakeLimb fake;
  TrackingEnv env;
};

TEST(TrackingEnvTest, HomePostureReachesTheFirstPointLikeALeg) {
  Fixture f;
  const JointVector q = f.env.q_home_rad();
  const Eigen::Vector2d p0 = f.env.gait().points()[0].p_W_m;
  EXPECT_LT((ForwardKinematics(f.limb, q)[3] - p0).norm(), 1e-9);
  EXPECT_GT(q[0], 0.0);  // thigh forward
  EXPECT_LT(q[1], 0.0);  // knee bent backwards
  f.env.Reset();
  EXPECT_EQ(f.fake.reset_count, 1);
  EXPECT_LT((f.fake.state().endpoint_W_m() - p0).norm(), 1e-9);
  // Closest to the hint among the postures on the point: moving along the null space costs.
  const JointVector hint(30 * kPi / 180, -60 * kPi / 180, 30 * kPi / 180);
  const EndpointJacobianMatrix J = EndpointJacobian(f.limb, q);
  const Eigen::Vector3d n = J.row(0).transpose().cross(Eigen::Vector3d(J(1, 0), J(1, 1), J(1, 2)));
  EXPECT_NEAR(n.normalized().dot(q - hint), 0.0, 1e-6);
}

// SetGait: the next attempt tracks the new gait from its own home posture; a gait the limb cannot
// track is refused naming its key, and the env keeps the gait it had.
TEST(TrackingEnvTest, SetGaitChangesTheNextAttemptsGaitAndHome) {
  Fixture f;
  const double nominal_stride =
      f.env.gait().points().back().p_W_m.x() - f.env.gait().points().front().p_W_m.x();
  GaitConfig longer = f.task.gait;
  longer.stride_m = 0.2;
  longer.type = "ellipse";
  f.env.SetGait(longer);
  f.env.Reset();
  const std::vector<GaitPoint>& plan = f.env.plan();
  double min_x = 1e9, max_x = -1e9;
  for (const GaitPoint& p : plan) {
    min_x = std::min(min_x, p.p_W_m.x());
    max_x = std::max(max_x, p.p_W_m.x());
  }
  EXPECT_NEAR(max_x - min_x, 0.2, 1e-9);
  EXPECT_GT(max_x - min_x, nominal_stride + 0.03);
  EXPECT_LT((f.fake.state().endpoint_W_m() - plan.front().p_W_m).norm(), 1e-9);
  EXPECT_EQ(f.env.config().gait.type, "ellipse");

  GaitConfig bad = longer;
  bad.stride_m = -1.0;
  try {
    f.env.SetGait(bad);
    FAIL() << "a negative stride was accepted";
  } catch (const base::InvalidField& e) {
    EXPECT_NE(std::string(e.what()).find("gait.stride_m"), std::string::npos) << e.what();
  }
  EXPECT_EQ(f.env.config().gait.stride_m, 0.2);
}

TEST(TrackingEnvTest, StateOfAKnownPoseAndTarget) {
  TaskConfig t;
  t.state.include_velocities = true;
  t.state.include_previous_action = true;
  Fixture f(t);
  Eigen::VectorXd s = f.env.Reset();
  ASSERT_EQ(s.size(), 11);
  ASSERT_EQ(f.env.state_size(), 11);
  const Eigen::Vector2d p = f.fake.state().endpoint_W_m();
  const Eigen::Vector2d target = f.env.plan()[1].p_W_m;
  EXPECT_EQ(f.env.target_index(), 1);
  EXPECT_NEAR(s[0], std::atan2(target.y() - p.y(), target.x() - p.x()) / kPi, 1e-12);
  EXPECT_NEAR(s[1], (target - p).norm() / 0.02, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s[2 + i], f.env.q_home_rad()[i] / kPi, 1e-12);
  for (int i = 5; i < 11; ++i) EXPECT_EQ(s[i], 0.0);
  // The first swing point lies up and forward of point 0: the angle is in (0, π/2).
  EXPECT_GT(s[0], 0.0);
  EXPECT_LT(s[0], 0.5);
  const StepResult r = f.env.Step(2);  // (−0.5, −0.5, +0.5)
  EXPECT_NEAR(r.state[5], -1.0, 1e-12);
  EXPECT_NEAR(r.state[7], 1.0, 1e-12);
  EXPECT_NEAR(r.state[8], -1.0, 1e-12);
  EXPECT_NEAR(r.state[10], 1.0, 1e-12);
}

TEST(TrackingEnvTest, CommandHistoryNewestFirst) {
  TaskConfig t;
  t.state.include_previous_action = true;
  t.state.previous_actions = 3;
  Fixture f(t);
  Eigen::VectorXd s = f.env.Reset();
  ASSERT_EQ(s.size(), 5 + 9);
  for (int i = 5; i < 14; ++i) EXPECT_EQ(s[i], 0.0);
  // Four commands (scale 0.5 rad/s): the state holds the last three, newest first.
  const std::vector<JointVector> commands{{0.1, 0, 0}, {0, 0.2, 0}, {0, 0, 0.3}, {-0.4, 0, 0.05}};
  for (const JointVector& c : commands) s = f.env.StepCommand(c).state;
  for (int age = 0; age < 3; ++age) {
    const JointVector& c = commands[3 - age];
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(s[5 + 3 * age + j], c[j] / 0.5, 1e-12) << age << j;
  }
  // A Reset forgets them.
  s = f.env.Reset();
  for (int i = 5; i < 14; ++i) EXPECT_EQ(s[i], 0.0);
}

TEST(TrackingEnvTest, CosSinEncodingHasUnitDirection) {
  TaskConfig t;
  t.state.angle_encoding = "cos_sin";
  Fixture f(t);
  const Eigen::VectorXd s = f.env.Reset();
  ASSERT_EQ(s.size(), 6);
  EXPECT_NEAR(std::hypot(s[0], s[1]), 1.0, 1e-12);
  const Eigen::Vector2d v = f.env.plan()[1].p_W_m - f.fake.state().endpoint_W_m();
  EXPECT_NEAR(s[0], v.normalized().x(), 1e-12);
}

TEST(TrackingEnvTest, ActionDecoding) {
  Fixture f;
  ASSERT_EQ(f.env.num_actions(), 27);
  EXPECT_EQ(f.env.DecodeAction(0), JointVector(-0.5, -0.5, -0.5));
  EXPECT_EQ(f.env.DecodeAction(13), JointVector(0, 0, 0));
  EXPECT_EQ(f.env.DecodeAction(26), JointVector(0.5, 0.5, 0.5));
  EXPECT_EQ(f.env.DecodeAction(1 * 9 + 2 * 3 + 0), JointVector(0, 0.5, -0.5));
  for (int a = 0; a < 27; ++a) {
    for (int b = 0; b < a; ++b) EXPECT_NE(f.env.DecodeAction(a), f.env.DecodeAction(b));
  }
  f.env.Reset();
  const JointVector q0 = f.fake.state().q_rad;
  f.env.Step(1 * 9 + 2 * 3 + 0);
  EXPECT_EQ(f.fake.command(), JointVector(0, 0.5, -0.5));
  EXPECT_NEAR((f.fake.state().q_rad - q0 - 0.01 * JointVector(0, 0.5, -0.5)).norm(), 0, 1e-15);

  TaskConfig t;
  t.actions.levels_rad_s = {-1.0, 1.0};
  Fixture two(t);
  EXPECT_EQ(two.env.num_actions(), 8);
  EXPECT_EQ(two.env.DecodeAction(5), JointVector(1, -1, 1));
}

// A reference goes to the limb whole (its speed clamped to the limb's limit) and its speed is the
// step's command; a discrete action still goes as a speed command and leaves no reference.
TEST(TrackingEnvTest, StepReferenceHandsTheWholeReferenceToTheLimb) {
  Fixture f;
  f.env.Reset();
  f.env.Step(26);
  EXPECT_FALSE(f.fake.reference().has_value());
  EXPECT_EQ(f.fake.command(), JointVector(0.5, 0.5, 0.5));
  const JointReference reference{JointVector(0.4, -1.2, 0.5), JointVector(0.1, -30.0, 0.2),
                                 JointVector(1.5, -0.25, 0.125)};
  const StepResult r = f.env.StepReference(reference);
  ASSERT_TRUE(f.fake.reference().has_value());
  EXPECT_EQ(f.fake.reference()->q_rad, reference.q_rad);
  EXPECT_EQ(f.fake.reference()->omega_rad_s, JointVector(0.1, -20.0, 0.2));  // the 20 rad/s limit
  EXPECT_EQ(f.fake.reference()->tau_ff_nm, reference.tau_ff_nm);
  EXPECT_EQ(r.info.omega_cmd_rad_s, JointVector(0.1, -20.0, 0.2));
}

TEST(TrackingEnvTest, ReachingAPointPaysReachAndAdvancesTheTarget) {
  Fixture f;
  f.env.Reset();
  const StepResult r = StepToTarget(f.env, f.limb);
  EXPECT_TRUE(r.info.reached);
  EXPECT_LT(r.info.distance_m, 0.005);
  EXPECT_DOUBLE_EQ(r.info.terms.reach, 10.0);
  EXPECT_EQ(r.info.point, 1);
  EXPECT_EQ(f.env.target_index(), 2);
  EXPECT_FALSE(r.done());
  EXPECT_NEAR(r.reward, r.info.terms.total(), 1e-12);
  EXPECT_NEAR(r.reward, 10.0 + 1.0 - 0.1, 1e-12);  // reach + progress + step
  // The state now points at the new target.
  const Eigen::Vector2d v = f.env.plan()[2].p_W_m - f.fake.state().endpoint_W_m();
  EXPECT_NEAR(r.state[1], v.norm() / 0.02, 1e-12);

  TaskConfig off;
  off.reward.reach = 0;
  Fixture g(off);
  g.env.Reset();
  const StepResult r2 = StepToTarget(g.env, g.limb);
  EXPECT_TRUE(r2.info.reached);
  EXPECT_EQ(r2.info.terms.reach, 0.0);
}

TEST(TrackingEnvTest, RewardTermsAreNamedAndSummedInDeclarationOrder) {
  const RewardTerms a{.reach = 1,
                      .progress = 2,
                      .step = 4,
                      .fail = 8,
                      .torque_balance = 16,
                      .path = 32,
                      .foot_angle = 64};
  EXPECT_EQ(a.values(), (std::array<double, RewardTerms::kNumTerms>{1, 2, 4, 8, 16, 32, 64}));
  const std::array<std::string, RewardTerms::kNumTerms> names{
      "reach", "progress", "step", "fail", "torque_balance", "path", "foot_angle"};
  for (std::size_t k = 0; k < names.size(); ++k) EXPECT_EQ(RewardTerms::kNames[k], names[k]);
  RewardTerms sum;
  sum += a;
  sum += a;
  EXPECT_EQ(sum.values(), (std::array<double, RewardTerms::kNumTerms>{2, 4, 8, 16, 32, 64, 128}));
  EXPECT_EQ(sum.total(), 2 * a.total());
}

TEST(TrackingEnvTest, AStepCostsStepAndNothingElse) {
  Fixture f;
  f.env.Reset();
  const StepResult r = f.env.Step(13);  // all joints still
  EXPECT_DOUBLE_EQ(r.info.terms.step, -0.1);
  EXPECT_EQ(r.info.terms.progress, 0.0);  // the distance did not go down
  EXPECT_EQ(r.info.terms.reach, 0.0);
  EXPECT_EQ(r.info.terms.fail, 0.0);
  EXPECT_EQ(r.info.terms.torque_balance, 0.0);
  EXPECT_EQ(r.info.terms.path, 0.0);
  EXPECT_DOUBLE_EQ(r.reward, -0.1);
  EXPECT_EQ(r.info.fail_cause, FailCause::kNone);
  EXPECT_FALSE(r.done());
}

TEST(TrackingEnvTest, ProgressBinaryAndProportional) {
  Fixture f;
  f.env.Reset();
  const double d0 = (f.env.target().p_W_m - f.fake.state().endpoint_W_m()).norm();
  StepResult r = StepToTarget(f.env, f.limb, 0.3);  // closer, not reached
  ASSERT_FALSE(r.info.reached);
  EXPECT_LT(r.info.distance_m, d0);
  EXPECT_DOUBLE_EQ(r.info.terms.progress, 1.0);
  r = StepToTarget(f.env, f.limb, -0.3);  // away
  EXPECT_EQ(r.info.terms.progress, 0.0);

  TaskConfig t;
  t.reward.progress_mode = "proportional";
  t.reward.progress = 2.0;
  Fixture g(t);
  g.env.Reset();
  const double e0 = (g.env.target().p_W_m - g.fake.state().endpoint_W_m()).norm();
  r = StepToTarget(g.env, g.limb, 0.3);
  EXPECT_NEAR(r.info.terms.progress, 2.0 * (e0 - r.info.distance_m) / 0.001, 1e-9);
  EXPECT_GT(r.info.terms.progress, 0.0);
  const double e1 = r.info.distance_m;
  r = StepToTarget(g.env, g.limb, -0.3);
  EXPECT_NEAR(r.info.terms.progress, 2.0 * (e1 - r.info.distance_m) / 0.001, 1e-9);
  EXPECT_LT(r.info.terms.progress, 0.0);
}

TEST(TrackingEnvTest, FailuresPayFailAndEndTheAttempt) {
  {  // too far from the path: terminal
    Fixture f;
    f.env.Reset();
    StepResult r;
    double err_before = 0;
    for (int i = 0; i < 20 && !r.done(); ++i) {  // 4 mm steps up and back, off the path
      err_before = r.info.path_err_m;
      r = f.env.StepCommand(SpeedsFor(f.limb, f.fake.state().q_rad, {-0.002, 0.0035}, 0.01));
    }
    EXPECT_EQ(r.info.fail_cause, FailCause::kTooFar);
    EXPECT_GT(r.info.path_err_m, 0.03);
    EXPECT_LE(err_before, 0.03);  // it ended at the first step beyond the fail distance
    EXPECT_DOUBLE_EQ(r.info.terms.fail, -50.0);
    EXPECT_TRUE(r.terminal);
    EXPECT_FALSE(r.truncated);
    EXPECT_FALSE(r.info.reached);
    EXPECT_EQ(f.env.fail_counts()[static_cast<int>(FailCause::kTooFar)], 1);
  }
  {  // the limb's interference flag: terminal
    Fixture f;
    f.env.Reset();
    f.fake.force_interference = Interference::kSelfContact;
    const StepResult r = f.env.Step(13);
    EXPECT_EQ(r.info.fail_cause, FailCause::kInterference);
    EXPECT_EQ(r.info.interference, Interference::kSelfContact);
    EXPECT_DOUBLE_EQ(r.info.terms.fail, -50.0);
    EXPECT_TRUE(r.terminal);
  }
  {  // too many steps on one point: a truncation
    TaskConfig t;
    t.max_steps_per_point = 5;
    Fixture f(t);
    f.env.Reset();
    for (int i = 0; i < 4; ++i) EXPECT_FALSE(f.env.Step(13).done()) << i;
    const StepResult r = f.env.Step(13);
    EXPECT_EQ(r.info.fail_cause, FailCause::kTimeout);
    EXPECT_DOUBLE_EQ(r.info.terms.fail, -50.0);
    EXPECT_TRUE(r.truncated);
    EXPECT_FALSE(r.terminal);
  }
  {  // fail weight off
    TaskConfig t;
    t.reward.fail = 0;
    Fixture f(t);
    f.env.Reset();
    f.fake.force_interference = Interference::kJointLimit;
    const StepResult r = f.env.Step(13);
    EXPECT_TRUE(r.done());
    EXPECT_EQ(r.info.terms.fail, 0.0);
  }
}

TEST(TrackingEnvTest, TorqueBalancePenaltyAndDelta) {
  const JointVector tau_a(3.0, -1.0, 0.5);  // pairs 2, 0.5, 2.5: D = 5/3
  const auto pairs = TorqueDifferencePairs(tau_a);
  EXPECT_DOUBLE_EQ(pairs[0], 2.0);
  EXPECT_DOUBLE_EQ(pairs[1], 0.5);
  EXPECT_DOUBLE_EQ(pairs[2], 2.5);
  EXPECT_NEAR(TorqueDifference(tau_a), 5.0 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(TorqueDifference(JointVector(-2, 2, 2)), 0.0);  // magnitudes balanced

  TaskConfig t;
  t.reward.torque_balance = 0.2;
  t.reward.torque_mode = "penalty";
  t.reward.torque_scale_nm = 2.0;
  Fixture f(t);
  f.fake.tau_override = tau_a;
  f.env.Reset();
  StepResult r = f.env.Step(13);
  EXPECT_NEAR(r.info.terms.torque_balance, -0.2 * (5.0 / 3.0) / 2.0, 1e-12);
  EXPECT_NEAR(r.info.torque_diff_nm, 5.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.info.torque_diff_pairs_nm[2], 2.5);
  // A schedule's scale multiplies the weight: off, then a quarter of it.
  f.env.SetTorqueBalanceScale(0.0);
  EXPECT_EQ(f.env.Step(13).info.terms.torque_balance, 0.0);
  f.env.SetTorqueBalanceScale(0.25);
  EXPECT_NEAR(f.env.Step(13).info.terms.torque_balance, -0.25 * 0.2 * (5.0 / 3.0) / 2.0, 1e-12);

  t.reward.torque_mode = "delta";
  Fixture g(t);
  g.fake.tau_override = tau_a;
  g.env.Reset();
  g.fake.tau_override = JointVector(1.0, -1.0, 0.5);  // D = (0 + 0.5 + 0.5) / 3, down
  r = g.env.Step(13);
  EXPECT_DOUBLE_EQ(r.info.terms.torque_balance, 0.2);
  r = g.env.Step(13);  // unchanged: no reward
  EXPECT_EQ(r.info.terms.torque_balance, 0.0);
  g.fake.tau_override = tau_a;  // up
  r = g.env.Step(13);
  EXPECT_EQ(r.info.terms.torque_balance, 0.0);
  EXPECT_NEAR(r.reward, -0.1, 1e-12);
}

TEST(TrackingEnvTest, FootAngleTermCostsTheDriftFromHome) {
  TaskConfig t;
  t.reward.foot_angle = 0.2;
  t.reward.foot_angle_scale_rad = 0.5;
  Fixture f(t);
  f.env.Reset();
  // Only the ankle turns: 0.3 rad/s for one 10 ms step moves θ3 by 3 mrad.
  StepResult r = f.env.StepCommand(JointVector(0, 0, 0.3));
  const double drift = f.fake.state().q_rad.sum() - f.env.q_home_rad().sum();
  EXPECT_NEAR(drift, 0.003, 1e-12);
  EXPECT_NEAR(r.info.terms.foot_angle, -0.2 * (drift / 0.5) * (drift / 0.5), 1e-15);
  EXPECT_NEAR(r.reward, r.info.terms.total(), 1e-15);
  // Knee and hip turning oppositely keep the foot's angle: no cost.
  f.env.Reset();
  r = f.env.StepCommand(JointVector(0.2, -0.2, 0));
  EXPECT_NEAR(r.info.terms.foot_angle, 0.0, 1e-15);
}

TEST(TrackingEnvTest, PathTermCostsTheDistanceToThePath) {
  TaskConfig t;
  t.reward.path = 0.5;
  Fixture f(t);
  f.env.Reset();
  const StepResult r = f.env.StepCommand(
      SpeedsFor(f.limb, f.fake.state().q_rad, {0.0, -0.004}, 0.01));  // below the stance line
  EXPECT_GT(r.info.path_err_m, 0.003);
  EXPECT_NEAR(r.info.path_err_m, f.env.path().Distance(f.fake.state().endpoint_W_m()), 1e-15);
  EXPECT_NEAR(r.info.terms.path, -0.5 * r.info.path_err_m / 0.001, 1e-12);
}

TEST(TrackingEnvTest, CompletedCycleAndTheNextOne) {
  Fixture f;
  Eigen::VectorXd s = f.env.Reset();
  StepResult r;
  int steps = 0;
  double last_offset = 0;
  do {
    r = StepToTarget(f.env, f.limb);
    ++steps;
    ASSERT_TRUE(r.info.reached) << steps;
    EXPECT_GE(r.info.ground_offset_m, last_offset - 1e-12);  // G only moves forward
    last_offset = r.info.ground_offset_m;
  } while (!r.done() && steps < 100);
  EXPECT_EQ(steps, 40);
  EXPECT_TRUE(r.info.cycle_completed);
  EXPECT_EQ(r.info.point, 40);
  EXPECT_EQ(r.info.fail_cause, FailCause::kNone);
  EXPECT_TRUE(r.truncated);  // the gait goes on: bootstrap
  EXPECT_FALSE(r.terminal);
  EXPECT_NEAR(r.info.ground_offset_m, 0.16, 1e-3);
  EXPECT_TRUE(f.env.cycle_completed());
  EXPECT_EQ(f.env.target_index(), 40);  // still a valid point for logging
  s = f.env.ContinueNextCycle();
  EXPECT_EQ(f.env.cycle(), 1);
  EXPECT_EQ(f.env.target_index(), 1);
  EXPECT_NEAR(f.env.cycle_ground_offset_m(), 0.16, 1e-12);
  EXPECT_LT((s - r.state).norm(), 1e-15);  // the state at completion already showed point 1
  EXPECT_EQ(f.fake.reset_count, 1);        // no re-pose
  r = StepToTarget(f.env, f.limb);
  EXPECT_EQ(r.info.cycle, 1);
  EXPECT_EQ(r.info.step, 0);
  EXPECT_NEAR(r.info.ground_offset_m, 0.16, 1e-9);  // swing: G stands still

  TaskConfig t;
  t.completion_is_terminal = true;
  Fixture g(t);
  g.env.Reset();
  do r = StepToTarget(g.env, g.limb);
  while (!r.done());
  EXPECT_TRUE(r.terminal);
  EXPECT_FALSE(r.truncated);
}

TEST(TrackingEnvTest, RampAppearsAndThePlanClearsIt) {
  TaskConfig t;
  t.ramp.enabled = true;
  t.ramp.appear_probability = 1.0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Fixture f(t, seed);
    f.env.Reset();
    const std::vector<GaitPoint> nominal = f.env.gait().points();
    int appeared_at = f.env.ramp() ? 1 : -1;
    StepResult r;
    for (int i = 0; i < 40 && !r.done(); ++i) {
      r = StepToTarget(f.env, f.limb);
      ASSERT_NE(r.info.fail_cause, FailCause::kRamp) << "seed " << seed;
      if (r.info.ramp_appeared) appeared_at = f.env.target_index();
    }
    ASSERT_TRUE(f.env.ramp().has_value()) << seed;
    ASSERT_GT(appeared_at, 0);
    const RampGeometry ramp = *f.env.ramp();
    ASSERT_TRUE(f.fake.ramp().has_value());
    EXPECT_DOUBLE_EQ(f.fake.ramp()->x0_m, ramp.x0_m);
    EXPECT_GE(ramp.center_x_m(), -0.08);
    EXPECT_LE(ramp.center_x_m(), 0.08);
    for (int i = 0; i <= 40; ++i) {
      const Eigen::Vector2d p = f.env.plan()[i].p_W_m;
      if (i < appeared_at) {
        EXPECT_EQ(p, nominal[i].p_W_m) << i;  // the past is not re-planned
      } else {
        EXPECT_GE(ramp.DistanceToSurface(p), 0.010 - 1e-12) << "seed " << seed << " point " << i;
      }
    }
    // The next cycle is planned over the ramp from its first point.
    if (r.info.cycle_completed) {
      f.env.ContinueNextCycle();
      for (const GaitPoint& g : f.env.plan()) {
        EXPECT_GE(ramp.DistanceToSurface(g.p_W_m), 0.010 - 1e-12);
      }
    }
  }
}

// ramp.per_cycle: a chain of cycles meets many ramps, each leaving without moving the plan under
// the foot; without it the chain keeps its first ramp.
TEST(TrackingEnvTest, PerCycleRampsLeaveWhereTheFootIsClear) {
  for (const bool per_cycle : {false, true}) {
    TaskConfig t;
    t.ramp.enabled = true;
    t.ramp.appear_probability = 1.0;
    t.ramp.per_cycle = per_cycle;
    Fixture f(t, 4);
    f.env.Reset();
    std::set<double> ramps;
    int removals = 0;
    constexpr int kCycles = 16;
    for (int cycle = 0; cycle < kCycles; ++cycle) {
      StepResult r;
      for (int i = 0; i < 60 && !r.done(); ++i) {
        const Eigen::Vector2d target_before = f.env.target().p_W_m;
        const bool had_ramp = f.env.ramp().has_value();
        r = StepToTarget(f.env, f.limb);
        ASSERT_NE(r.info.fail_cause, FailCause::kRamp) << per_cycle << " cycle " << cycle;
        if (f.env.ramp()) ramps.insert(f.env.ramp()->x0_m);
        if (had_ramp && !f.env.ramp()) {
          ++removals;
          // The point just reached is where the target was, and the path is no further from the
          // foot than before: the removal moved nothing near it.
          EXPECT_EQ(f.env.plan()[f.env.target_index() - 1].p_W_m, target_before);
          EXPECT_LE(f.env.path().Distance(r.info.endpoint_W_m), r.info.path_err_m + 1e-12);
          EXPECT_FALSE(f.fake.ramp().has_value());
        }
      }
      ASSERT_TRUE(r.info.cycle_completed) << per_cycle << " cycle " << cycle;
      if (cycle + 1 < kCycles) {
        const bool had_ramp = f.env.ramp().has_value();
        f.env.ContinueNextCycle();
        if (had_ramp && !f.env.ramp()) ++removals;
        if (f.env.ramp()) ramps.insert(f.env.ramp()->x0_m);
      }
    }
    if (per_cycle) {
      EXPECT_GE(ramps.size(), 8u) << "a chain of 16 cycles meets many ramps";
      EXPECT_GE(removals, 8);
    } else {
      EXPECT_EQ(ramps.size(), 1u) << "without per_cycle the first ramp stays";
      EXPECT_EQ(removals, 0);
    }
  }
}

TEST(TrackingEnvTest, FootOnTheRampIsARampFailure) {
  TaskConfig t;
  t.ramp.enabled = true;
  t.ramp.appear_probability = 1.0;
  Fixture f(t, 3);
  f.env.Reset();
  StepResult r;
  while (!f.env.ramp() && !r.done()) r = StepToTarget(f.env, f.limb);
  ASSERT_TRUE(f.env.ramp().has_value());
  // Push the toe 5 mm into the ramp's top, near the endpoint's x.
  const RampGeometry ramp = *f.env.ramp();
  const Eigen::Vector2d p = f.fake.state().endpoint_W_m();
  const Eigen::Vector2d goal(ramp.center_x_m(), ramp.height_m - 0.005);
  const double dt = 0.01;
  for (int i = 0; i < 50 && !r.done(); ++i) {
    const Eigen::Vector2d e = goal - f.fake.state().endpoint_W_m();
    const Eigen::Vector2d dp = e.norm() > 0.004 ? Eigen::Vector2d(0.004 * e.normalized()) : e;
    r = f.env.StepCommand(SpeedsFor(f.limb, f.fake.state().q_rad, dp, dt));
  }
  (void)p;
  ASSERT_TRUE(r.done());
  EXPECT_EQ(r.info.fail_cause, FailCause::kRamp);
  EXPECT_TRUE(r.info.contacts.ramp[2]);
  EXPECT_DOUBLE_EQ(r.info.terms.fail, -50.0);
  EXPECT_TRUE(r.terminal);
}

TEST(TrackingEnvTest, SameSeedSameRunDifferentSeedDifferentRamp) {
  TaskConfig t;
  t.ramp.enabled = true;
  t.ramp.appear_probability = 0.7;
  const auto run = [&](std::uint64_t seed) {
    Fixture f(t, seed);
    std::mt19937_64 policy(99);
    std::uniform_int_distribution<int> action(0, 26);
    std::vector<double> trace;
    for (int attempt = 0; attempt < 6; ++attempt) {
      f.env.Reset();
      for (int i = 0; i < 60; ++i) {
        // Mostly toward the target so that points get reached and the ramp gets its chance.
        const StepResult r = i % 3 == 0 ? f.env.Step(action(policy)) : StepToTarget(f.env, f.limb);
        trace.push_back(r.reward);
        trace.push_back(r.info.endpoint_W_m.x());
        if (r.done()) break;
      }
      trace.push_back(f.env.ramp() ? f.env.ramp()->x0_m : 1e9);
    }
    return trace;
  };
  const auto a = run(5), b = run(5), c = run(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(TrackingEnvTest, ConfigErrorsNameTheKey) {
  LimbConfig limb;
  TerrainConfig terrain;
  FakeLimb fake(limb, terrain);
  const auto message = [&](const TaskConfig& t) -> std::string {
    try {
      TrackingEnv env(fake, limb, terrain, t, 1);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  TaskConfig t;
  t.actions.levels_rad_s = {-6.0, 0.0, 6.0};  // beyond the 5 rad/s limit
  EXPECT_NE(message(t).find("actions.levels_rad_s[0]"), std::string::npos);
  t = TaskConfig{};
  t.actions.levels_rad_s = {0.5, 0.5};
  EXPECT_NE(message(t).find("actions.levels_rad_s[1]"), std::string::npos);
  t = TaskConfig{};
  t.reward.step = 0.1;
  EXPECT_NE(message(t).find("reward.step"), std::string::npos);
  t = TaskConfig{};
  t.reward.torque_mode = "ratio";
  EXPECT_NE(message(t).find("reward.torque_mode"), std::string::npos);
  t = TaskConfig{};
  t.reach_threshold_m = 0;
  EXPECT_NE(message(t).find("task.reach_threshold_m"), std::string::npos);
  t = TaskConfig{};
  t.home_hint_deg = {30, 10, 0};  // knee beyond its 5° limit
  EXPECT_NE(message(t).find("task.home_hint_deg[1]"), std::string::npos);
  t = TaskConfig{};
  t.gait.center_x_m = 0.6;  // out of reach
  EXPECT_NE(message(t).find("gait"), std::string::npos);
  t = TaskConfig{};
  t.state.distance_scale_m = 0;
  EXPECT_NE(message(t).find("state.distance_scale_m"), std::string::npos);
}

TEST(TrackingEnvTest, PointsFileGaitRuns) {
  const auto path = std::filesystem::temp_directory_path() / "gaitlab_env_points.csv";
  std::ofstream(path) << "x,y,phase\n-0.04,0.01,stance\n-0.02,0.04,swing\n0.02,0.04,swing\n"
                         "0.04,0.01,swing\n0.0,0.01,stance\n";
  TaskConfig t;
  t.gait.type = "points";
  t.gait.points_file = path.string();
  Fixture f(t);
  f.env.Reset();
  EXPECT_LT((f.fake.state().endpoint_W_m() - Eigen::Vector2d(-0.04, 0.01)).norm(), 1e-9);
  StepResult r;
  int steps = 0;
  // Steps of at most 4 mm toward each target.
  while (!r.done() && steps < 200) {
    const Eigen::Vector2d e = f.env.target().p_W_m - f.fake.state().endpoint_W_m();
    const Eigen::Vector2d dp = e.norm() > 0.004 ? Eigen::Vector2d(0.004 * e.normalized()) : e;
    r = f.env.StepCommand(SpeedsFor(f.limb, f.fake.state().q_rad, dp, 0.01));
    ++steps;
  }
  EXPECT_TRUE(r.info.cycle_completed);
  EXPECT_EQ(r.info.fail_cause, FailCause::kNone);
  EXPECT_NEAR(r.info.ground_offset_m, 0.08, 0.005);  // within the reach threshold
}

// The env on each plant (tests/sim2d/plants.h): seeded attempts repeat step for step, another seed
// draws other ramps, and the ramp the env draws is the one the plant holds.
class TrackingEnvOnPlantTest : public ::testing::TestWithParam<testing::PlantMaker> {};

TEST_P(TrackingEnvOnPlantTest, SeededAttemptsRepeatAndTheRampIsThePlants) {
  const LimbConfig limb;
  const TerrainConfig terrain;
  TaskConfig t;
  t.ramp.enabled = true;
  t.ramp.appear_probability = 0.7;
  const auto run = [&](std::uint64_t seed) {
    const std::unique_ptr<Plant> plant =
        GetParam()(SimConfig{}, limb, LoadConfig{}, terrain, MotorConfig{});
    TrackingEnv env(*plant, limb, terrain, t, seed);
    std::mt19937_64 policy(99);
    std::uniform_int_distribution<int> action(0, 26);
    std::vector<double> trace;
    for (int attempt = 0; attempt < 4; ++attempt) {
      env.Reset();
      for (int i = 0; i < 60; ++i) {
        const StepResult r = i % 3 == 0 ? env.Step(action(policy)) : StepToTarget(env, limb, 0.5);
        trace.push_back(r.reward);
        trace.push_back(r.info.endpoint_W_m.x());
        EXPECT_EQ(env.ramp().has_value(), plant->ramp().has_value());
        if (env.ramp() && plant->ramp()) {
          EXPECT_EQ(env.ramp()->x0_m, plant->ramp()->x0_m);
        }
        if (r.done()) break;
      }
      trace.push_back(env.ramp() ? env.ramp()->x0_m : 1e9);
    }
    return trace;
  };
  const auto a = run(5), b = run(5), c = run(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

INSTANTIATE_TEST_SUITE_P(Plants, TrackingEnvOnPlantTest, ::testing::ValuesIn(testing::AllPlants()),
                         testing::PlantName);

}  // namespace
}  // namespace sim2d
