// The motor model of sim2d/motor.h: the mounting, the host's velocity law and the implicit
// evaluation of the firmware's law with armature and friction (the wire's fixed point is the
// protocol's: tests/hw/mit_protocol_test.cpp).
#include "sim2d/motor.h"

#include <cmath>
#include <iostream>
#include <numbers>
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

// ODrive's controller (motor.model: odrive_cascade), by hand against controller.cpp at f9b5419c.
OdriveGains HandGains() {
  OdriveGains g;
  g.pos_gain_rad_s_per_rad = 10.0;
  g.vel_gain_nm_s_per_rad = 2.0;
  g.vel_integrator_gain_nm_per_rad = 0.0;
  g.vel_limit_rad_s = 3.0;
  g.torque_limit_nm = 18.0;
  g.loop_hz = 8000.0;
  return g;
}
constexpr double kTick = 1.0 / 8000.0;

TEST(Motor, OdriveCascadeProportionalTerms) {
  const OdriveGains g = HandGains();
  // vel_des = 10·(0.1 − 0) + 0.2 = 1.2; v_err = 1.2 − 0.5 = 0.7; torque = 0.3 + 2·0.7.
  const ImpedanceCommand input{0.1, 0.2, 123.0, 456.0, 0.3};  // kp, kd are not the drive's
  const CascadeTick t = OdriveCascade(g, input, 0.0, 0.5, 0.0, kTick);
  EXPECT_NEAR(t.torque_nm, 0.3 + 2.0 * 0.7, 1e-12);
  EXPECT_FALSE(t.limited);
  EXPECT_EQ(t.vel_integrator_nm, 0.0);  // no integrator gain
  // The integrator's torque adds before the limit.
  EXPECT_NEAR(OdriveCascade(g, input, 0.0, 0.5, -0.4, kTick).torque_nm, 1.7 - 0.4, 1e-12);
}

TEST(Motor, OdriveCascadeIntegratorAccumulatesAndIsClamped) {
  OdriveGains g = HandGains();
  g.vel_integrator_gain_nm_per_rad = 5.0;
  const ImpedanceCommand input{0.1, 0.2, 0, 0, 0.3};
  double integrator = 0.0;
  for (int k = 0; k < 8; ++k)
    integrator = OdriveCascade(g, input, 0.0, 0.5, integrator, kTick).vel_integrator_nm;
  // Eight ticks of 5 N·m/rad × 125 µs × 0.7 rad/s.
  EXPECT_NEAR(integrator, 8 * 5.0 * kTick * 0.7, 1e-15);
  // A plant's sub-step of eight ticks at once accumulates the same.
  EXPECT_NEAR(OdriveCascade(g, input, 0.0, 0.5, 0.0, 8 * kTick).vel_integrator_nm, integrator,
              1e-15);
  g.vel_integrator_limit_nm = 0.001;
  EXPECT_DOUBLE_EQ(OdriveCascade(g, input, 0.0, 0.5, 0.0009, 1.0).vel_integrator_nm, 0.001);
  EXPECT_DOUBLE_EQ(OdriveCascade(g, input, 0.0, 5.0, -0.0009, 1.0).vel_integrator_nm, -0.001);
}

TEST(Motor, OdriveCascadeSaturatesAndDecaysItsIntegrator) {
  OdriveGains g = HandGains();
  g.vel_integrator_gain_nm_per_rad = 5.0;
  // τ_ff alone is clamped to ±Tlim before use; with the velocity term it is far beyond.
  const ImpedanceCommand input{0.0, 0.0, 0, 0, 30.0};
  const CascadeTick t = OdriveCascade(g, input, 0.0, -1.0, 2.0, kTick);
  EXPECT_TRUE(t.limited);
  EXPECT_DOUBLE_EQ(t.torque_nm, 18.0);
  EXPECT_NEAR(t.vel_integrator_nm, 2.0 * 0.99, 1e-15);  // the firmware's 0.99 per tick
  EXPECT_NEAR(OdriveCascade(g, input, 0.0, -1.0, 2.0, 8 * kTick).vel_integrator_nm,
              2.0 * std::pow(0.99, 8), 1e-12);
  const ImpedanceCommand pull{0.0, 0.0, 0, 0, -30.0};
  EXPECT_DOUBLE_EQ(OdriveCascade(g, pull, 0.0, 1.0, 0.0, kTick).torque_nm, -18.0);
}

TEST(Motor, OdriveCascadeLimitsTheVelocitySetpoint) {
  OdriveGains g = HandGains();
  // 10 × 1 rad + 0.5 rad/s asks for 10.5 rad/s: the setpoint stops at 3.
  const ImpedanceCommand far{1.0, 0.5, 0, 0, 0.0};
  EXPECT_NEAR(OdriveCascade(g, far, 0.0, 1.0, 0.0, kTick).torque_nm, 2.0 * (3.0 - 1.0), 1e-12);
  EXPECT_NEAR(OdriveCascade(g, ImpedanceCommand{-1.0, 0, 0, 0, 0}, 0.0, 1.0, 0.0, kTick).torque_nm,
              2.0 * (-3.0 - 1.0), 1e-12);
  // Vel_FF itself is clamped before the position term adds to it: 3 + 10·0.01, then clamped.
  const ImpedanceCommand fast_ff{0.01, 5.0, 0, 0, 0.0};
  EXPECT_NEAR(OdriveCascade(g, fast_ff, 0.0, 0.0, 0.0, kTick).torque_nm, 2.0 * 3.0, 1e-12);
  const ImpedanceCommand back_ff{-0.05, 5.0, 0, 0, 0.0};  // 3 − 0.5 = 2.5, not 5 − 0.5
  EXPECT_NEAR(OdriveCascade(g, back_ff, 0.0, 0.0, 0.0, kTick).torque_nm, 2.0 * 2.5, 1e-12);
  g.enable_vel_limit = false;
  EXPECT_NEAR(OdriveCascade(g, far, 0.0, 5.0, 0.0, kTick).torque_nm, 2.0 * (10.5 - 5.0), 1e-12);
}

// The implicit form the plants solve is the tick's law at the sub-step's end, in and out of the
// velocity limit, and the defaults are the firmware's in its own units.
TEST(Motor, OdriveCascadeLawIsTheTickAtTheSubStepsEnd) {
  OdriveGains g = HandGains();
  g.torque_limit_nm = 1e9;
  constexpr double kH = 1e-3;
  for (const ImpedanceCommand& input :
       {ImpedanceCommand{0.12, 0.3, 0, 0, 0.4}, ImpedanceCommand{0.9, 0.3, 0, 0, 0.4}}) {
    const double q = 0.05, integrator = 0.25;
    const LinearLaw law = OdriveCascadeLaw(g, input, q, integrator, kH);
    for (double w_end : {-0.5, 0.0, 0.8}) {
      const double tick = OdriveCascade(g, input, q + kH * w_end, w_end, integrator, kH).torque_nm;
      // Within the limit the two agree exactly; at it the law holds the setpoint of θ, the tick
      // that of θ⁺ (both at the limit here).
      EXPECT_NEAR(law.tau0_nm - law.damping_nm_s_per_rad * w_end, tick, 1e-12)
          << input.p_ref_rad << " " << w_end;
    }
  }
}

TEST(Motor, OdriveDefaultsAreTheFirmwaresInItsUnits) {
  MotorConfig motor;
  EXPECT_EQ(motor.law(), MotorLaw::kMitImpedance);
  const OdriveFirmwareGains fw = OdriveFirmwareUnits(motor.odrive(1), motor.gear_ratio[1]);
  EXPECT_NEAR(fw.pos_gain, 20.0, 1e-12);
  EXPECT_NEAR(fw.vel_gain, 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(fw.vel_integrator_gain, 2.0 / 6.0, 1e-12);
  EXPECT_NEAR(fw.vel_limit, 2.0, 1e-12);
  EXPECT_TRUE(std::isinf(fw.vel_integrator_limit));
  // Behind a 9:1 reduction the drive turns 9 times as far for the same joint gains.
  OdriveGains g = HandGains();
  g.vel_integrator_gain_nm_per_rad = 4.0;
  g.vel_integrator_limit_nm = 9.0;
  const OdriveFirmwareGains geared = OdriveFirmwareUnits(g, 9.0);
  EXPECT_NEAR(geared.pos_gain, 10.0, 1e-12);
  EXPECT_NEAR(geared.vel_gain, 2.0 * 2.0 * std::numbers::pi / 81.0, 1e-12);
  EXPECT_NEAR(geared.vel_integrator_gain, 4.0 * 2.0 * std::numbers::pi / 81.0, 1e-12);
  EXPECT_NEAR(geared.vel_integrator_limit, 1.0, 1e-12);
  EXPECT_NEAR(geared.vel_limit, 3.0 * 9.0 / (2.0 * std::numbers::pi), 1e-12);
}

TEST(Motor, TheDrivesRunTheLawTheModelNames) {
  const JointVector q(0.6, -1.1, 0.4), w(0.3, -0.2, 0.5);
  const Plant plant = PlantAt(3.0, q, w);
  const ImpedanceCommands commands{ImpedanceCommand{0.61, 0.5, 10, 5, 1.0},
                                   ImpedanceCommand{-1.1, -0.1, 20, 5, -2.0},
                                   ImpedanceCommand{0.35, 0.0, 60, 4, 0.0}};
  constexpr double kH = 1e-3;
  MotorConfig motor;
  MotorDrives drives;
  // The default is the MIT law, bit for bit.
  const MotorTorques mit = drives.SubStep(commands, motor, q, w, plant.m, plant.b, kH);
  const MotorTorques direct = ImplicitMotorTorques(commands, motor, q, w, plant.m, plant.b, kH);
  EXPECT_EQ(mit.motor_nm, direct.motor_nm);
  EXPECT_EQ(mit.accel_rad_s2, direct.accel_rad_s2);
  EXPECT_EQ(drives.vel_integrator_nm(), JointVector::Zero());
  // The cascade: its torque is the tick's at the end of the sub-step, and the integrator moves.
  motor.model = "odrive_cascade";
  motor.odrive_vel_gain_nm_s_per_rad = {3.0, 3.0, 1.0};
  motor.odrive_vel_integrator_gain_nm_per_rad = {20.0, 20.0, 5.0};
  const MotorTorques cascade = drives.SubStep(commands, motor, q, w, plant.m, plant.b, kH);
  const JointVector w_end = w + kH * cascade.accel_rad_s2;
  for (int i = 0; i < kNumJoints; ++i) {
    const CascadeTick tick =
        OdriveCascade(motor.odrive(i), commands[i], q[i] + kH * w_end[i], w_end[i], 0.0, kH);
    EXPECT_NEAR(cascade.motor_nm[i], tick.torque_nm, 1e-9) << i;
    EXPECT_NEAR(drives.vel_integrator_nm()[i], tick.vel_integrator_nm, 1e-12) << i;
    EXPECT_NE(drives.vel_integrator_nm()[i], 0.0) << i;
  }
  EXPECT_NE(cascade.motor_nm, mit.motor_nm);
  drives.Reset();
  EXPECT_EQ(drives.vel_integrator_nm(), JointVector::Zero());
}

TEST(Motor, TheFeedbacksPhaseIsWithinItsPeriod) {
  MotorConfig motor;
  motor.odrive_feedback_phase_s = 0.02;
  try {
    base::Check(motor, "motor");
    ADD_FAILURE() << "a phase beyond the period accepted";
  } catch (const base::InvalidField& e) {
    EXPECT_EQ(e.key(), "motor.odrive_feedback_phase_s");
  }
  motor.model = "odrive";
  EXPECT_THROW(base::Check(motor, "motor"), base::InvalidField);
}

}  // namespace
}  // namespace sim2d
