// The Plant contract, on every plant (tests/sim2d/plants.h): the Box2D engine made by the factory
// and the test plant, which shares no code with it beyond the engine-neutral sim2d.
#include "sim2d/plant.h"

#include <cstring>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "base/fields.h"
#include "sim2d/box2d/sim_limb.h"
#include "sim2d/engines/engines.h"
#include "sim2d/kinematics.h"

#include "tests/sim2d/motor_inverse_dynamics.h"
#include "tests/sim2d/plants.h"

namespace sim2d {
namespace {

using testing::PlantMaker;
constexpr double kDeg = std::numbers::pi / 180;

LoadConfig Load(double mass_kg) {
  LoadConfig load;
  load.mass_kg = mass_kg;
  return load;
}

/// The foot well clear of the ground (endpoint 37 mm up), inside every joint limit.
JointVector ClearPose() {
  return JointVector(45, -90, 45) * kDeg;
}

class PlantTest : public ::testing::TestWithParam<PlantMaker> {
 protected:
  std::unique_ptr<Plant> Make(double mass_kg = 3.0) const {
    return GetParam()(SimConfig{}, LimbConfig{}, Load(mass_kg), TerrainConfig{}, MotorConfig{});
  }
};

// The same commands from the same reset give bit-identical states: for two plants, and for one
// plant whose history differs.
TEST_P(PlantTest, ResetIsDeterministic) {
  const auto run = [](Plant& plant, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> level(-1, 1);
    plant.Reset(ClearPose());
    std::vector<LimbState> trace;
    for (int k = 0; k < 600; ++k) {
      plant.Command(0.5 * JointVector(level(rng), level(rng), level(rng)));
      plant.Advance();
      trace.push_back(plant.state());
      if (plant.state().interference != Interference::kNone || k % 200 == 199) {
        plant.Reset(ClearPose());
      }
    }
    return trace;
  };
  const auto same = [](const std::vector<LimbState>& a, const std::vector<LimbState>& b) {
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (std::memcmp(a[k].q_rad.data(), b[k].q_rad.data(), sizeof(double) * kNumJoints) != 0 ||
          std::memcmp(a[k].tau_nm.data(), b[k].tau_nm.data(), sizeof(double) * kNumJoints) != 0 ||
          a[k].t_s != b[k].t_s || a[k].interference != b[k].interference) {
        return false;
      }
    }
    return true;
  };
  const std::unique_ptr<Plant> a = Make(), b = Make();
  const std::vector<LimbState> ta = run(*a, 7);
  EXPECT_TRUE(same(ta, run(*b, 7)));
  EXPECT_TRUE(same(ta, run(*a, 7)));  // a's history differs now
  EXPECT_FALSE(same(ta, run(*b, 8)));
  EXPECT_GT((ta.back().q_rad - ClearPose()).norm(), 0.01);  // the commands moved the limb
}

// A variation changes the plant from the next Reset on, and only then.
TEST_P(PlantTest, VariationChangesThePlantFromTheNextReset) {
  const std::unique_ptr<Plant> plant = Make(3.0);
  const double foot_mass = plant->dynamics().links()[2].mass_kg;
  PlantVariation v;
  v.payload_scale = 1.5;
  v.link_mass_scale = {1.0, 1.2, 1.0};
  v.friction_scale = 2.0;
  v.torque_scale = 0.9;
  v.extra_latency_s = 0.004;
  plant->SetVariation(v);
  EXPECT_EQ(plant->dynamics().links()[2].mass_kg, foot_mass);
  EXPECT_EQ(plant->motor().latency_s, MotorConfig{}.latency_s);
  plant->Reset(ClearPose());
  EXPECT_NEAR(plant->dynamics().links()[2].mass_kg, foot_mass + 0.5 * 3.0, 1e-12);
  EXPECT_NEAR(plant->dynamics().links()[1].mass_kg, 1.2 * LimbConfig{}.link_mass_kg[1], 1e-12);
  EXPECT_NEAR(plant->motor().coulomb_friction_nm[0], 2 * MotorConfig{}.coulomb_friction_nm[0],
              1e-12);
  EXPECT_NEAR(plant->motor().torque_scale, 0.9, 1e-12);
  EXPECT_NEAR(plant->motor().latency_s, MotorConfig{}.latency_s + 0.004, 1e-12);
  // The held pose's torques are the heavier plant's statics, plus the doubled friction of what
  // creep is left (the weaker motor sags until its position term makes up 10 %).
  for (int k = 0; k < 100; ++k) plant->Advance();
  const JointVector q_prev = plant->state().q_rad, w_prev = plant->state().omega_rad_s;
  plant->Advance();
  const LimbState& s = plant->state();
  LimbConfig heavier_shank;
  heavier_shank.link_mass_kg[1] *= 1.2;
  const LimbDynamics heavier(heavier_shank, Load(4.5), 9.81);
  const JointVector expected = testing::MotorInverseDynamics(
      heavier, plant->motor(), 0.5 * (q_prev + s.q_rad), 0.5 * (w_prev + s.omega_rad_s),
      (s.omega_rad_s - w_prev) / 0.01);
  EXPECT_LT((s.tau_nm - expected).cwiseAbs().maxCoeff(), 0.03);
  const JointVector nominal = StaticTorques(LimbConfig{}, Load(3.0), 9.81, s.q_rad);
  EXPECT_GT((s.tau_nm - nominal).cwiseAbs().maxCoeff(), 0.5);  // the variation shows
  // A default variation restores the nominal plant.
  plant->SetVariation(PlantVariation{});
  plant->Reset(ClearPose());
  EXPECT_EQ(plant->dynamics().links()[2].mass_kg, foot_mass);
}

// The emulator's path: a raw motor command holds a pose with the right feed-forward; with every
// gain and torque zero the motors apply nothing.
TEST_P(PlantTest, ImpedanceCommandsFollowTheMotorLaw) {
  const std::unique_ptr<Plant> plant = Make(3.0);
  const JointVector q = ClearPose();
  plant->Reset(q);
  const JointVector g = StaticTorques(plant->limb_config(), Load(3.0), 9.81, q);
  for (int i = 0; i < kNumJoints; ++i) {
    plant->SetImpedance(i, ImpedanceCommand{q[i], 0.0, 50.0, 2.0, g[i]});
  }
  for (int k = 0; k < 100; ++k) plant->Advance();
  EXPECT_LT((plant->state().q_rad - q).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((plant->state().tau_nm - g).cwiseAbs().maxCoeff(), 0.01);
  for (int i = 0; i < kNumJoints; ++i) plant->SetImpedance(i, ImpedanceCommand{});
  plant->Advance();
  EXPECT_EQ(plant->state().tau_nm.norm(), 0.0);
  EXPECT_LT(plant->state().omega_rad_s[0], 0.0);  // the loaded leg swings back under gravity
}

// A speed command is reached, once the integral action has removed the friction's lag.
TEST_P(PlantTest, VelocityCommandsMoveTheJoints) {
  const std::unique_ptr<Plant> plant = Make(0.0);
  plant->Reset(ClearPose());
  const JointVector omega(0.3, -0.3, 0.3);
  plant->Command(omega);
  for (int k = 0; k < 80; ++k) plant->Advance();
  const JointVector q0 = plant->state().q_rad;
  for (int k = 0; k < 20; ++k) plant->Advance();
  const JointVector mean = (plant->state().q_rad - q0) / (20 * plant->control_period_s());
  EXPECT_LT((mean - omega).cwiseAbs().maxCoeff(), 0.05 * 0.3) << mean.transpose();
  EXPECT_EQ(plant->state().interference, Interference::kNone);
}

// A joint driven into its limit stops there and flags the interference.
TEST_P(PlantTest, JointAtItsLimitIsInterference) {
  const std::unique_ptr<Plant> plant = Make(0.0);
  plant->Reset(ClearPose());
  plant->Command(JointVector(0.0, 2.0, -2.0));  // the knee straightens towards its 5° limit
  int k = 0;
  while (plant->state().interference == Interference::kNone && k++ < 200) plant->Advance();
  const LimbState& s = plant->state();
  EXPECT_EQ(s.interference, Interference::kJointLimit);
  EXPECT_TRUE(s.at_limit[1]);
  EXPECT_NEAR(s.q_rad[1], plant->limb_config().joint_upper_deg[1] * kDeg, 1.0 * kDeg);
}

TEST_P(PlantTest, TheRampIsWherePlaced) {
  const std::unique_ptr<Plant> plant = Make();
  EXPECT_FALSE(plant->ramp().has_value());
  plant->PlaceRamp(RampPlacement{0.2});
  ASSERT_TRUE(plant->ramp().has_value());
  EXPECT_EQ(plant->ramp()->x0_m, 0.2);
  plant->Reset(ClearPose());
  EXPECT_TRUE(plant->ramp().has_value());  // a reset keeps it
  plant->PlaceRamp(std::nullopt);
  EXPECT_FALSE(plant->ramp().has_value());
}

// Wires the plant is given: one that reports every reading off the truth by a known amount, and
// one that delivers every command limp (no gains, no torque).
class OffsetWire final : public WireModel {
 public:
  static constexpr double kAngle_rad = 1e-3;
  static constexpr double kSpeed_rad_s = 0.05;
  ImpedanceCommand CommandOverTheWire(const MotorConfig&, int,
                                      const ImpedanceCommand& c) const override {
    return c;
  }
  JointReading ReadingOverTheWire(const MotorConfig&, int, const JointReading& t) const override {
    return {t.q_rad + kAngle_rad, t.omega_rad_s + kSpeed_rad_s, t.tau_nm};
  }
};
class LimpWire final : public WireModel {
 public:
  ImpedanceCommand CommandOverTheWire(const MotorConfig&, int,
                                      const ImpedanceCommand& c) const override {
    return {c.p_ref_rad, c.omega_ref_rad_s, 0.0, 0.0, 0.0};
  }
  JointReading ReadingOverTheWire(const MotorConfig&, int, const JointReading& t) const override {
    return t;
  }
};

// What the plant measures is what the injected wire reports; with motor.quantize off, the truth.
TEST_P(PlantTest, ReadingsCrossTheInjectedWire) {
  for (const bool quantize : {true, false}) {
    MotorConfig motor;
    motor.quantize = quantize;
    const std::unique_ptr<Plant> plant =
        GetParam().make(SimConfig{}, LimbConfig{}, Load(3.0), TerrainConfig{}, motor,
                        std::make_shared<OffsetWire>(), SensorConfig{});
    plant->Reset(ClearPose());
    plant->Command(JointVector(0.3, -0.3, 0.3));
    for (int k = 0; k < 20; ++k) {
      plant->Advance();
      const LimbState& s = plant->state();
      const double dq = quantize ? OffsetWire::kAngle_rad : 0.0;
      const double dw = quantize ? OffsetWire::kSpeed_rad_s : 0.0;
      EXPECT_LT((s.measured.q_rad - s.q_rad - JointVector::Constant(dq)).cwiseAbs().maxCoeff(),
                1e-12)
          << quantize;
      EXPECT_LT((s.measured.omega_rad_s - s.omega_rad_s - JointVector::Constant(dw))
                    .cwiseAbs()
                    .maxCoeff(),
                1e-12)
          << quantize;
    }
  }
}

// The host's commands act as the injected wire delivers them: limp ones let the loaded leg fall
// from where a bypassed wire (motor.quantize off) holds it.
TEST_P(PlantTest, CommandsCrossTheInjectedWire) {
  for (const bool quantize : {true, false}) {
    MotorConfig motor;
    motor.quantize = quantize;
    const std::unique_ptr<Plant> plant =
        GetParam().make(SimConfig{}, LimbConfig{}, Load(3.0), TerrainConfig{}, motor,
                        std::make_shared<LimpWire>(), SensorConfig{});
    plant->Reset(ClearPose());
    plant->Command(JointVector::Zero());
    for (int k = 0; k < 50; ++k) plant->Advance();
    const double moved = (plant->state().q_rad - ClearPose()).cwiseAbs().maxCoeff();
    if (quantize) {
      EXPECT_GT(moved, 5 * kDeg);
    } else {
      EXPECT_LT(moved, 1 * kDeg);
    }
  }
}

// motor.model: odrive_cascade with gains for the 3 kg limb (pos_gain × vel_gain near the MIT
// law's kp, the integrator's zero below the position loop's bandwidth).
MotorConfig OdriveMotor() {
  MotorConfig motor;
  motor.model = "odrive_cascade";
  motor.odrive_pos_gain_rad_s_per_rad = {4.0, 4.0, 15.0};
  motor.odrive_vel_gain_nm_s_per_rad = {5.0, 5.0, 4.0};
  motor.odrive_vel_integrator_gain_nm_per_rad = {10.0, 10.0, 8.0};
  return motor;
}

// A position step through the emulator's path (Set_Input_Pos with no feed-forward): the drive's
// integrator carries the loaded leg's weight and the error goes to zero; without it the joints sag
// by the weight over the cascade's stiffness, vel_gain × pos_gain.
TEST_P(PlantTest, OdriveCascadeStepResponseSettles) {
  const JointVector q0 = ClearPose();
  const JointVector target = q0 + JointVector(5, -5, 5) * kDeg;
  for (const bool integrator : {true, false}) {
    MotorConfig motor = OdriveMotor();
    if (!integrator) motor.odrive_vel_integrator_gain_nm_per_rad = {0, 0, 0};
    const std::unique_ptr<Plant> plant =
        GetParam()(SimConfig{}, LimbConfig{}, Load(3.0), TerrainConfig{}, motor);
    plant->Reset(q0);
    for (int i = 0; i < kNumJoints; ++i) {
      plant->SetImpedance(i, ImpedanceCommand{target[i], 0.0, 0.0, 0.0, 0.0});
    }
    for (int k = 0; k < 1000; ++k) plant->Advance();  // 10 s: the integrator's mode rings down
    const LimbState& s = plant->state();
    EXPECT_LT(s.omega_rad_s.cwiseAbs().maxCoeff(), 1e-3) << integrator;
    if (integrator) {
      EXPECT_LT((s.q_rad - target).cwiseAbs().maxCoeff(), 1e-4) << (s.q_rad - target).transpose();
    } else {
      const JointVector g = StaticTorques(plant->limb_config(), Load(3.0), 9.81, s.q_rad);
      for (int i = 0; i < kNumJoints; ++i) {
        const double stiffness = motor.position_stiffness_nm_per_rad(i);
        EXPECT_NEAR(target[i] - s.q_rad[i], g[i] / stiffness, 0.05 * std::abs(g[i] / stiffness))
            << i;
      }
    }
  }
}

// Under odrive_cascade the host reads the drives' cyclic estimates: sampled at each control step's
// end (phase = period = the control period) and arriving 0.5 ms later, the reading a step holds is
// the state one step before; arriving at once, the present state.
TEST_P(PlantTest, OdriveFeedbackIsTheLastEstimateReceived) {
  for (const double latency_s : {0.0005, 0.0}) {
    MotorConfig motor = OdriveMotor();
    motor.quantize = false;
    motor.odrive_feedback_period_s = SimConfig{}.control_period_s;
    motor.odrive_feedback_phase_s = motor.odrive_feedback_period_s;
    motor.odrive_feedback_latency_s = latency_s;
    const std::unique_ptr<Plant> plant =
        GetParam()(SimConfig{}, LimbConfig{}, Load(3.0), TerrainConfig{}, motor);
    plant->Reset(ClearPose());
    plant->Command(JointVector(0.3, -0.3, 0.3));
    LimbState before = plant->state();
    for (int k = 0; k < 30; ++k) {
      plant->Advance();
      const LimbState& s = plant->state();
      const LimbState& sampled = latency_s > 0 ? before : s;
      EXPECT_EQ(s.measured.q_rad, sampled.q_rad) << latency_s << " step " << k;
      EXPECT_EQ(s.measured.omega_rad_s, sampled.omega_rad_s) << latency_s << " step " << k;
      before = s;
    }
    EXPECT_GT(std::abs(before.omega_rad_s[0]), 0.2);  // the joints were moving
  }
}

// A reference reaches the motors unchanged: with no wire and no latency, a plant under
// CommandReference moves bit for bit as one under the same fields as raw impedance commands; on a
// wire, the reference crosses it (the limp wire drops the gains and the limb falls).
TEST_P(PlantTest, AReferenceReachesTheMotorsAsItsImpedanceCommand) {
  MotorConfig motor;
  motor.quantize = false;
  motor.latency_s = 0.0;
  const auto make = [&](const MotorConfig& m, std::shared_ptr<const WireModel> wire) {
    return GetParam().make(SimConfig{}, LimbConfig{}, Load(3.0), TerrainConfig{}, m,
                           std::move(wire), SensorConfig{});
  };
  const std::unique_ptr<Plant> referenced = make(motor, testing::MakeTestWire());
  const std::unique_ptr<Plant> raw = make(motor, testing::MakeTestWire());
  const JointVector q = ClearPose();
  const JointReference reference{q + JointVector(0.02, -0.03, 0.01), JointVector(0.2, -0.3, 0.1),
                                 StaticTorques(LimbConfig{}, Load(3.0), 9.81, q)};
  referenced->Reset(q);
  raw->Reset(q);
  referenced->CommandReference(reference);
  for (int j = 0; j < kNumJoints; ++j) {
    raw->SetImpedance(j, {reference.q_rad[j], reference.omega_rad_s[j], motor.kp_nm_per_rad[j],
                          motor.kd_nm_s_per_rad[j], reference.tau_ff_nm[j]});
  }
  for (int k = 0; k < 30; ++k) {
    referenced->Advance();
    raw->Advance();
    ASSERT_EQ(referenced->state().q_rad, raw->state().q_rad) << "step " << k;
    ASSERT_EQ(referenced->state().tau_nm, raw->state().tau_nm) << "step " << k;
  }
  EXPECT_GT((referenced->state().q_rad - q).cwiseAbs().maxCoeff(), 0.01);  // it moved

  motor.quantize = true;
  const std::unique_ptr<Plant> limp = make(motor, std::make_shared<LimpWire>());
  limp->Reset(q);
  limp->CommandReference({q, JointVector::Zero(), JointVector::Zero()});
  for (int k = 0; k < 50; ++k) limp->Advance();
  EXPECT_GT((limp->state().q_rad - q).cwiseAbs().maxCoeff(), 5 * kDeg);
}

INSTANTIATE_TEST_SUITE_P(Plants, PlantTest, ::testing::ValuesIn(testing::AllPlants()),
                         testing::PlantName);

// The factory: the key's allowed values are its table's names, an unknown name is refused naming
// the key, and the Box2D row builds the very limb the Box2D constructor does.
TEST(EnginesTest, TheTableNamesTheKeysValues) {
  const auto names = engines::EngineNames();
  ASSERT_EQ(names.size(), 1u);
  EXPECT_EQ(names[0], "box2d");
  EXPECT_EQ(engines::EngineConfig{}.name, "box2d");
  EXPECT_NO_THROW(base::Check(engines::EngineConfig{}, "sim"));
}

TEST(EnginesTest, AnUnknownEngineIsRefusedNamingTheKey) {
  engines::EngineConfig mujoco;
  mujoco.name = "mujoco";
  try {
    engines::MakePlant(mujoco, SimConfig{}, LimbConfig{}, LoadConfig{}, TerrainConfig{},
                       MotorConfig{}, testing::MakeTestWire());
    ADD_FAILURE() << "mujoco was accepted";
  } catch (const base::InvalidField& e) {
    EXPECT_EQ(e.key(), "sim.engine");
    EXPECT_NE(e.value().find("mujoco"), std::string::npos) << e.value();
    EXPECT_NE(e.expected().find("box2d"), std::string::npos) << e.expected();
  }
}

TEST(EnginesTest, TheBox2DRowIsTheBox2DLimb) {
  const std::unique_ptr<Plant> made =
      engines::MakePlant(engines::EngineConfig{}, SimConfig{}, LimbConfig{}, Load(3.0),
                         TerrainConfig{}, MotorConfig{}, testing::MakeTestWire());
  EXPECT_NE(dynamic_cast<box2d::SimLimb*>(made.get()), nullptr);
  box2d::SimLimb direct(SimConfig{}, LimbConfig{}, Load(3.0), TerrainConfig{}, MotorConfig{},
                        testing::MakeTestWire());
  for (Plant* p : {made.get(), static_cast<Plant*>(&direct)}) {
    p->Reset(ClearPose());
    p->Command(JointVector(0.2, -0.2, 0.1));
    for (int k = 0; k < 20; ++k) p->Advance();
  }
  EXPECT_EQ(std::memcmp(made->state().q_rad.data(), direct.state().q_rad.data(),
                        sizeof(double) * kNumJoints),
            0);
}

}  // namespace
}  // namespace sim2d
