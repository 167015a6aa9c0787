// The motor model of sim2d/motor.h: the mounting, the host's velocity law and the implicit
// evaluation of the firmware's law with armature and friction (the wire's fixed point is the
// protocol's: tests/hw/mit_protocol_test.cpp).
#include "sim2d/motor.h"

#include <cmath>
#include <iostream>
#include <string>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "sim2d/dynamics.h"

namespace sim2d {
namespace {

// The law the firmware runs, unsaturated, at one joint's state.
double Law(const ImpedanceCommand& c, double q, double w) {
  return c.kp_nm_per_rad * (c.p_ref_rad - q) + c.kd_nm_s_per_rad * (c.omega_ref_rad_s - w) +
         c.tau_ff_nm;
}

TEST(Motor, MountingMapsAreInverses) {
  const JointMount mount{-1, 2.5, 0.3};
  for (double q : {-1.0, 0.0, 0.7}) {
    EXPECT_NEAR(JointAngleFromMotor(mount, MotorPositionFromJoint(mount, q)), q, 1e-15);
  }
  EXPECT_DOUBLE_EQ(MotorPositionFromJoint(mount, 0.4), -2.5 * (0.4 - 0.3));
}

TEST(Motor, GainsOutsideTheProtocolRangesNameTheKey) {
  MotorConfig motor;
  motor.kd_nm_s_per_rad[1] = 6.0;  // the AK80-9's ceiling is 5
  try {
    base::Check(motor, "motor");
    ADD_FAILURE() << "kd above the protocol's range accepted";
  } catch (const base::InvalidField& e) {
    EXPECT_EQ(e.key(), "motor.kd_nm_s_per_rad[1]");
    EXPECT_NE(std::string(e.what()).find("within [0, 5] N·m·s/rad"), std::string::npos) << e.what();
  }
  // The same gain is fine behind a reduction: the motor sees kd / ratio².
  motor.gear_ratio[1] = 2.0;
  EXPECT_NO_THROW(base::Check(motor, "motor"));
  MotorConfig bad_direction;
  bad_direction.direction[2] = 0;
  try {
    base::Check(bad_direction, "motor");
    ADD_FAILURE() << "direction 0 accepted";
  } catch (const base::InvalidField& e) {
    EXPECT_EQ(e.key(), "motor.direction[2]");
  }
  MotorConfig flat;
  flat.ranges.v_max_rad_s = flat.ranges.v_min_rad_s;
  try {
    base::Check(flat, "motor");
    ADD_FAILURE() << "an empty velocity range accepted";
  } catch (const base::InvalidField& e) {
    EXPECT_EQ(e.key(), "motor.v_min_rad_s");
  }
}

TEST(Motor, ControllerIntegratesTheReferenceAndStopsWindingUp) {
  MotorConfig motor;
  MotorController controller(motor, 0.01);
  controller.Reset(JointVector(0.2, -1.0, 0.5));
  const JointVector inf = JointVector::Constant(INFINITY);
  const JointVector bias(1.5, -2.0, 0.1);
  ImpedanceCommands c =
      controller.Step(JointVector(0.5, 0, -1), JointVector(0.2, -1.0, 0.5), bias, -inf, inf);
  EXPECT_DOUBLE_EQ(c[0].p_ref_rad, 0.2 + 0.005);
  EXPECT_DOUBLE_EQ(c[2].p_ref_rad, 0.5 - 0.01);
  EXPECT_DOUBLE_EQ(c[0].omega_ref_rad_s, 0.5);
  EXPECT_DOUBLE_EQ(c[1].kp_nm_per_rad, motor.kp_nm_per_rad[1]);
  EXPECT_DOUBLE_EQ(c[1].kd_nm_s_per_rad, motor.kd_nm_s_per_rad[1]);
  EXPECT_DOUBLE_EQ(c[1].tau_ff_nm, -2.0);
  // A blocked hip: the reference leads the joint by at most torque_limit / kp.
  for (int k = 0; k < 10000; ++k) {
    c = controller.Step(JointVector(0.5, 0, 0), JointVector(0.2, -1.0, 0.5), bias, -inf, inf);
  }
  EXPECT_NEAR(c[0].p_ref_rad - 0.2, motor.torque_limit_nm / motor.kp_nm_per_rad[0], 1e-12);
  // Bounds hold the reference (the real limb's soft limits).
  c = controller.Step(JointVector(0, -5, 0), JointVector(0.2, -1.0, 0.5), bias, -inf,
                      JointVector(INFINITY, -1.01, INFINITY));
  EXPECT_LE(c[1].p_ref_rad, -1.01);
  motor.bias_feedforward = false;
  MotorController no_ff(motor, 0.01);
  EXPECT_EQ(no_ff.Step(JointVector::Zero(), JointVector::Zero(), bias, -inf, inf)[1].tau_ff_nm,
            0.0);
}

// A controller's reference goes out as it is, with the configured gains, its position bounded as
// the integrated one is; the velocity law then integrates on from the position sent.
TEST(Motor, FollowSendsTheReferenceWithTheConfiguredGains) {
  MotorConfig motor;
  MotorController controller(motor, 0.01);
  const JointVector q(0.2, -1.0, 0.5);
  controller.Reset(q);
  const JointVector inf = JointVector::Constant(INFINITY);
  const JointReference reference{JointVector(0.21, -1.02, 0.5 + 1.0), JointVector(0.3, -0.2, 0.1),
                                 JointVector(1.25, -2.5, 0.0625)};
  ImpedanceCommands c = controller.Follow(reference, q, -inf, inf);
  for (int j = 0; j < 2; ++j) {
    EXPECT_EQ(c[j].p_ref_rad, reference.q_rad[j]);
    EXPECT_EQ(c[j].omega_ref_rad_s, reference.omega_rad_s[j]);
    EXPECT_EQ(c[j].kp_nm_per_rad, motor.kp_nm_per_rad[j]);
    EXPECT_EQ(c[j].kd_nm_s_per_rad, motor.kd_nm_s_per_rad[j]);
    EXPECT_EQ(c[j].tau_ff_nm, reference.tau_ff_nm[j]);
  }
  // The ankle's 1 rad lead is past its windup band, 18 N·m / 60 N·m/rad = 0.3 rad.
  EXPECT_DOUBLE_EQ(c[2].p_ref_rad, 0.5 + 0.3);
  EXPECT_EQ(c[2].tau_ff_nm, 0.0625);
  // A soft limit bounds it too.
  c = controller.Follow(reference, q, -inf, JointVector(0.205, INFINITY, INFINITY));
  EXPECT_EQ(c[0].p_ref_rad, 0.205);
  c = controller.Step(JointVector(0.5, 0, 0), q, JointVector::Zero(), -inf, inf);
  EXPECT_DOUBLE_EQ(c[0].p_ref_rad, 0.205 + 0.005);
  EXPECT_DOUBLE_EQ(c[1].p_ref_rad, -1.02);
}

struct Plant {
  MassMatrix3 m;
  JointVector b;
};

Plant PlantAt(double mass_kg, const JointVector& q, const JointVector& w) {
  LoadConfig load;
  load.mass_kg = mass_kg;
  const LimbDynamics dynamics(LimbConfig{}, load, 9.81);
  return {dynamics.MassMatrix(q), dynamics.BiasTorques(q, w)};
}

// The solve's torque is the law at the end of the sub-step, and the joints' acceleration balances
// it against the armature, the friction (linearised) and the chain.
TEST(Motor, ImplicitTorqueSatisfiesTheLawAtTheEndOfTheSubStep) {
  const JointVector q(0.6, -1.1, 0.4), w(0.3, -0.2, 0.5);
  const Plant plant = PlantAt(3.0, q, w);
  const ImpedanceCommands commands{ImpedanceCommand{0.61, 0.5, 10, 5, 1.0},
                                   ImpedanceCommand{-1.1, -0.1, 20, 5, -2.0},
                                   ImpedanceCommand{0.35, 0.0, 60, 4, 0.0}};
  MotorConfig motor;
  constexpr double kH = 1e-3;
  const MotorTorques t = ImplicitMotorTorques(commands, motor, q, w, plant.m, plant.b, kH);
  const JointVector w_end = w + kH * t.accel_rad_s2;
  const JointVector q_end = q + kH * w_end;
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_NEAR(t.motor_nm[i], Law(commands[i], q_end[i], w_end[i]), 1e-9) << i;
  }
  // The links get the motor torque less the rotor's share and the friction, linearised over the
  // sub-step: f(ω) + h·f'(ω)·y.
  for (int i = 0; i < kNumJoints; ++i) {
    JointVector w_plus = w, w_minus = w;
    w_plus[i] += 1e-7;
    w_minus[i] -= 1e-7;
    const double slope =
        (FrictionTorques(motor, w_plus)[i] - FrictionTorques(motor, w_minus)[i]) / 2e-7;
    const double friction = FrictionTorques(motor, w)[i] + kH * slope * t.accel_rad_s2[i];
    EXPECT_NEAR(t.link_nm[i],
                t.motor_nm[i] - motor.armature_kg_m2[i] * t.accel_rad_s2[i] - friction, 1e-6);
  }
  // ...and with them the chain moves as the solve predicts: M·y + b = link torque.
  EXPECT_LT((plant.m * t.accel_rad_s2 + plant.b - t.link_nm).norm(), 1e-9);
}

TEST(Motor, SaturatedJointsHoldTheirLimitExactly) {
  const JointVector q(0.6, -1.1, 0.4), w = JointVector::Zero();
  const Plant plant = PlantAt(7.0, q, w);
  MotorConfig motor;
  // The hip asked for far more than 18 N·m, the ankle for far less than −18.
  const ImpedanceCommands commands{ImpedanceCommand{q[0] + 10, 0, 10, 5, 0},
                                   ImpedanceCommand{q[1], 0, 20, 5, 0},
                                   ImpedanceCommand{q[2] - 1, 0, 60, 4, 0}};
  const MotorTorques t = ImplicitMotorTorques(commands, motor, q, w, plant.m, plant.b, 1e-3);
  EXPECT_DOUBLE_EQ(t.motor_nm[0], motor.torque_limit_nm);
  EXPECT_DOUBLE_EQ(t.motor_nm[2], -motor.torque_limit_nm);
  EXPECT_LT(std::abs(t.motor_nm[1]), motor.torque_limit_nm);
  // A torque-constant error scales what the motor delivers, the limit included.
  motor.torque_scale = 0.8;
  const MotorTorques weak = ImplicitMotorTorques(commands, motor, q, w, plant.m, plant.b, 1e-3);
  EXPECT_DOUBLE_EQ(weak.motor_nm[0], 0.8 * motor.torque_limit_nm);
  // A reduction multiplies the joint-side limit.
  motor.torque_scale = 1.0;
  motor.gear_ratio[0] = 2.0;
  const MotorTorques geared = ImplicitMotorTorques(commands, motor, q, w, plant.m, plant.b, 1e-3);
  EXPECT_DOUBLE_EQ(geared.motor_nm[0], 2 * motor.torque_limit_nm);
}

// Why the law is evaluated implicitly: the unloaded foot (4.3e-4 kg·m² of its own) at kd = 4 and
// h = 1 ms has kd·h/I ≈ 9 without its armature, where an explicit law diverges; the armature and
// the implicit solve make any gain stable.
TEST(Motor, ImplicitDampingIsStableForAnyGain) {
  MotorConfig motor;
  motor.armature_kg_m2 = {0, 0, 0};
  motor.coulomb_friction_nm = {0, 0, 0};
  motor.viscous_friction_nm_s_per_rad = {0, 0, 0};
  motor.torque_limit_nm = 1e9;
  const double inertia = 4.3e-4, h = 1e-3;
  MassMatrix3 m = MassMatrix3::Identity();
  m(2, 2) = inertia;
  for (double kd : {4.0, 400.0}) {
    const ImpedanceCommand c{0.0, 0.5, 0.0, kd, 0.0};
    double w = 0;
    for (int k = 0; k < 50; ++k) {
      const MotorTorques t = ImplicitMotorTorques({ImpedanceCommand{}, ImpedanceCommand{}, c},
                                                  motor, JointVector::Zero(), JointVector(0, 0, w),
                                                  m, JointVector::Zero(), h);
      w += h * t.accel_rad_s2[2];
      EXPECT_LE(w, 0.5 + 1e-12) << "kd " << kd;  // approaches the reference without overshoot
    }
    EXPECT_NEAR(w, 0.5, 1e-4) << "kd " << kd;
  }
  double w_explicit = 0;
  for (int k = 0; k < 20; ++k) w_explicit += h * 4.0 * (0.5 - w_explicit) / inertia;
  EXPECT_GT(std::abs(w_explicit - 0.5), 1e6);
}

TEST(Motor, FrictionOpposesMotionAndRotorInertiaSlowsTheJoint) {
  MotorConfig motor;
  const JointVector f = FrictionTorques(motor, JointVector(1.0, -1.0, 0.0));
  EXPECT_NEAR(f[0], 0.27 + 0.02, 1e-9);
  EXPECT_NEAR(f[1], -0.27 - 0.02, 1e-9);
  EXPECT_EQ(f[2], 0.0);
  // A pure torque of 1 N·m on a free unit inertia: the armature adds to the inertia it turns.
  MassMatrix3 m = MassMatrix3::Identity() * 0.01;
  motor.coulomb_friction_nm = {0, 0, 0};
  motor.viscous_friction_nm_s_per_rad = {0, 0, 0};
  const ImpedanceCommands push{ImpedanceCommand{0, 0, 0, 0, 1.0}, ImpedanceCommand{},
                               ImpedanceCommand{}};
  const MotorTorques t = ImplicitMotorTorques(push, motor, JointVector::Zero(), JointVector::Zero(),
                                              m, JointVector::Zero(), 1e-3);
  EXPECT_NEAR(t.accel_rad_s2[0], 1.0 / (0.01 + motor.armature_kg_m2[0]), 1e-9);
  EXPECT_NEAR(t.link_nm[0], 0.01 * t.accel_rad_s2[0], 1e-12);
}

}  // namespace
}  // namespace sim2d
