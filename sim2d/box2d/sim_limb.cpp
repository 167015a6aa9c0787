#include "sim2d/box2d/sim_limb.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <box2d/box2d.h>

#include "base/demand.h"
#include "sim2d/cyclic_feedback.h"
#include "sim2d/kinematics.h"

// Box2D 2.4 times each phase of every b2World::Step with b2Timer, two gettimeofday calls a phase,
// into a b2Profile that gaitlab never reads (b2World::GetProfile): 12 % of a training step's time
// under the project's kvm-clock (measured with perf, 2026-12). libbox2d calls these through its
// PLT, so the definitions here take the place of its own for the whole process and the profile
// reads 0. Debian ships libbox2d as a shared library only; linking a static one would fail loudly
// here.
b2Timer::b2Timer() = default;
void b2Timer::Reset() {}
float b2Timer::GetMilliseconds() const {
  return 0.0f;
}

namespace sim2d::box2d {
namespace {

static_assert(static_cast<float>(SimLimb::kLinearSlop_m) == b2_linearSlop,
              "SimLimb::kLinearSlop_m must match Box2D");

constexpr double kDegToRad = std::numbers::pi / 180.0;
// The ground edge spans far beyond the limb's reach (0.5 m): any x the limb can touch.
constexpr double kGroundHalfLength_m = 10.0;

// Collision categories: terrain collides with every link; of the links only 1 and 3 collide with
// each other (adjacent links share a joint and never collide).
constexpr uint16 kTerrainBits = 0x0001;
constexpr std::array<uint16, kNumJoints> kLinkBits{0x0002, 0x0004, 0x0008};
constexpr std::array<uint16, kNumJoints> kLinkMasks{kTerrainBits | 0x0008, kTerrainBits,
                                                    kTerrainBits | 0x0002};

// Fixture tags, stored in b2FixtureUserData::pointer.
enum FixtureTag : uintptr_t { kTagGround = 1, kTagRamp = 2, kTagLink0 = 10 };

b2Vec2 ToB2(const Eigen::Vector2d& v) {
  return b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y()));
}
Eigen::Vector2d FromB2(const b2Vec2& v) {
  return {v.x, v.y};
}

bool AllFinite(const LimbState& s) {
  return s.q_rad.allFinite() && s.omega_rad_s.allFinite() && s.tau_nm.allFinite();
}

// kHost: under the host's law (the velocity law, or the controller's reference); kImpedance: a
// raw motor command (SetImpedance).
enum class JointMode { kHost, kImpedance };

}  // namespace

struct SimLimb::Impl {
  Impl(const SimConfig& s, const LimbConfig& l, const LoadConfig& ld, const TerrainConfig& t,
       const MotorConfig& mo, std::shared_ptr<const WireModel> w, const SensorConfig& se)
      : sim(s),
        limb(l),
        load(ld),
        terrain(t),
        motor(mo),
        wire(PlantWire(mo, std::move(w))),
        sensor(se),
        dynamics(l, ld, t.gravity_m_s2),
        model(l, ld.Modelled(), t.gravity_m_s2),
        controller(mo, s.control_period_s),
        feedback(mo) {}

  void ApplyVariation();
  void BuildWorld();
  void Pose(const JointVector& q_rad);
  void SubStep(const ImpedanceCommands& commands, JointVector& tau_sum, Contacts& contacts,
               std::array<bool, kNumJoints>& at_limit);
  void ControlStep();
  void ReadJoints(JointVector& q, JointVector& omega) const;
  void Measure();
  void QueueCommand();

  // As configured, and as they act this attempt (the variation applied).
  SimConfig sim;
  LimbConfig limb;
  LoadConfig load;
  TerrainConfig terrain;
  MotorConfig motor;
  std::shared_ptr<const WireModel> wire;  // NoWire() unless motor.quantize
  SensorConfig sensor;
  PlantVariation variation;
  bool variation_changed = false;
  LimbConfig plant_limb = limb;
  MotorConfig plant_motor = motor;
  double angle_noise_rad = 0.0;
  double velocity_noise_rad_s = 0.0;

  LimbDynamics dynamics;  // the true plant
  LimbDynamics model;     // the host controller's model (load.model_mass_kg)
  MotorController controller;
  MotorDrives drives;
  // What the host reads under odrive_cascade: the drives' cyclic estimates, not the present state.
  CyclicFeedback feedback;
  bool cyclic_feedback() const { return motor.law() == MotorLaw::kOdriveCascade; }
  double h_s = 0.0;
  JointVector lower_rad, upper_rad;
  double limit_tolerance_rad = 0.0;

  std::unique_ptr<b2World> world;
  b2Body* ground = nullptr;
  b2Body* ramp_body = nullptr;
  std::array<b2Body*, kNumJoints> links{};
  std::array<b2RevoluteJoint*, kNumJoints> joints{};
  std::optional<RampPlacement> ramp;

  // Commands: the host's, queued until they act (latency), or the emulator's, at once.
  struct Pending {
    double t_act_s;
    ImpedanceCommands commands;
  };
  std::deque<Pending> queue;
  ImpedanceCommands active{};
  std::array<JointMode, kNumJoints> mode{};
  JointVector omega_cmd = JointVector::Zero();  // the velocity command, held until replaced
  std::optional<JointReference> reference;      // the controller's, instead of the velocity law
  ImpedanceCommands impedance{};
  std::mt19937_64 noise_rng;
  LimbState state;
};

void SimLimb::Impl::ApplyVariation() {
  const VariedPlant p = variation.Apply(limb, load, motor, sensor);
  plant_limb = p.limb;
  dynamics = LimbDynamics(plant_limb, p.load, terrain.gravity_m_s2);
  model = LimbDynamics(limb, p.model_load, terrain.gravity_m_s2);
  plant_motor = p.motor;
  angle_noise_rad = p.angle_noise_rad;
  velocity_noise_rad_s = p.velocity_noise_rad_s;
}

void SimLimb::Impl::BuildWorld() {
  world = std::make_unique<b2World>(b2Vec2(0.0f, static_cast<float>(-terrain.gravity_m_s2)));
  world->SetAllowSleeping(false);

  b2BodyDef ground_def;
  ground = world->CreateBody(&ground_def);
  b2EdgeShape edge;
  edge.SetTwoSided(b2Vec2(static_cast<float>(-kGroundHalfLength_m), 0.0f),
                   b2Vec2(static_cast<float>(kGroundHalfLength_m), 0.0f));
  edge.m_radius = static_cast<float>(sim.terrain_skin_m);
  b2FixtureDef terrain_fixture;
  terrain_fixture.shape = &edge;
  terrain_fixture.friction = static_cast<float>(sim.friction);
  terrain_fixture.filter.categoryBits = kTerrainBits;
  terrain_fixture.userData.pointer = kTagGround;
  ground->CreateFixture(&terrain_fixture);

  // The ramp: a trapezoid on the ground, its rear base corner at the body origin.
  b2BodyDef ramp_def;
  ramp_def.enabled = false;
  ramp_body = world->CreateBody(&ramp_def);
  const float base = static_cast<float>(terrain.ramp_base_m);
  const float height = static_cast<float>(terrain.ramp_height_m);
  const float run = static_cast<float>(terrain.ramp_run_m);
  const b2Vec2 corners[4] = {b2Vec2(0.0f, 0.0f), b2Vec2(base, 0.0f), b2Vec2(base - run, height),
                             b2Vec2(run, height)};
  b2PolygonShape trapezoid;
  trapezoid.Set(corners, 4);
  trapezoid.m_radius = static_cast<float>(sim.terrain_skin_m);
  terrain_fixture.shape = &trapezoid;
  terrain_fixture.userData.pointer = kTagRamp;
  ramp_body->CreateFixture(&terrain_fixture);

  // The links, built at q = 0 (hanging straight down) so every joint's reference angle is 0. Each
  // body's origin is its upper joint and the link runs along its local −y.
  const float r = static_cast<float>(sim.link_radius_m);
  float y_top = static_cast<float>(limb.hip_height_m);
  for (int i = 0; i < kNumJoints; ++i) {
    const float length = static_cast<float>(limb.link_length_m[i]);
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(0.0f, y_top);
    b2Body* body = world->CreateBody(&def);

    b2FixtureDef fixture;
    fixture.density = 0.0f;  // mass data is set below, from the reference mechanics
    fixture.friction = static_cast<float>(sim.friction);
    fixture.filter.categoryBits = kLinkBits[i];
    fixture.filter.maskBits = kLinkMasks[i];
    fixture.userData.pointer = kTagLink0 + i;
    // A capsule: a box with exact (skinless) faces between two end circles. The foot's lower cap is
    // drawn in by its radius so that the endpoint is the foot's tip, the lowest point when the foot
    // stands vertical.
    const bool foot = i == kNumJoints - 1;
    const float axis_end = foot ? length - r : length;
    b2PolygonShape box;
    box.SetAsBox(r, 0.5f * axis_end, b2Vec2(0.0f, -0.5f * axis_end), 0.0f);
    box.m_radius = 0.0f;
    fixture.shape = &box;
    body->CreateFixture(&fixture);
    b2CircleShape cap;
    cap.m_radius = r;
    fixture.shape = &cap;
    cap.m_p.Set(0.0f, 0.0f);
    body->CreateFixture(&fixture);
    cap.m_p.Set(0.0f, -axis_end);
    body->CreateFixture(&fixture);

    const RigidLink& rigid = dynamics.links()[i];
    b2MassData mass;
    mass.mass = static_cast<float>(rigid.mass_kg);
    mass.center.Set(0.0f, static_cast<float>(-rigid.com_m));
    mass.I = static_cast<float>(rigid.inertia_joint_kg_m2);  // Box2D: about the body origin
    body->SetMassData(&mass);
    links[i] = body;

    b2RevoluteJointDef joint;
    joint.bodyA = i == 0 ? ground : links[i - 1];
    joint.bodyB = body;
    joint.localAnchorA =
        i == 0 ? b2Vec2(0.0f, y_top) : b2Vec2(0.0f, static_cast<float>(-limb.link_length_m[i - 1]));
    joint.localAnchorB.SetZero();
    joint.referenceAngle = 0.0f;
    joint.enableLimit = true;
    joint.lowerAngle = static_cast<float>(lower_rad[i]);
    joint.upperAngle = static_cast<float>(upper_rad[i]);
    joint.collideConnected = false;
    joints[i] = static_cast<b2RevoluteJoint*>(world->CreateJoint(&joint));
    y_top -= length;
  }
  if (ramp) {
    ramp_body->SetTransform(b2Vec2(static_cast<float>(ramp->x0_m), 0.0f), 0.0f);
    ramp_body->SetEnabled(true);
  }
}

void SimLimb::Impl::ReadJoints(JointVector& q, JointVector& omega) const {
  for (int i = 0; i < kNumJoints; ++i) {
    q[i] = joints[i]->GetJointAngle();
    omega[i] = joints[i]->GetJointSpeed();
  }
}

void SimLimb::Impl::Pose(const JointVector& q_rad) {
  const JointPositions p = ForwardKinematics(limb, q_rad);
  const JointVector theta = AbsoluteAngles(q_rad);
  for (int i = 0; i < kNumJoints; ++i) {
    links[i]->SetTransform(ToB2(p[i]), static_cast<float>(theta[i]));
    links[i]->SetLinearVelocity(b2Vec2_zero);
    links[i]->SetAngularVelocity(0.0f);
  }
}

void SimLimb::Impl::SubStep(const ImpedanceCommands& commands, JointVector& tau_sum,
                            Contacts& contacts, std::array<bool, kNumJoints>& at_limit) {
  // The motors' law over this sub-step, evaluated implicitly against the true mechanics.
  JointVector q, omega;
  ReadJoints(q, omega);
  const MotorTorques tau = drives.SubStep(commands, plant_motor, q, omega, dynamics.MassMatrix(q),
                                          dynamics.BiasTorques(q, omega), h_s);
  // Motor i turns link i (below) and reacts on link i−1 (the static rig for the hip). The links
  // get what is left after the rotor's inertia and the friction.
  for (int i = 0; i < kNumJoints; ++i) {
    links[i]->ApplyTorque(static_cast<float>(tau.link_nm[i]), true);
    if (i > 0) links[i - 1]->ApplyTorque(static_cast<float>(-tau.link_nm[i]), true);
  }
  if (dynamics.endpoint_weight_n() > 0) {
    b2Body* foot = links[kNumJoints - 1];
    const b2Vec2 tip =
        foot->GetWorldPoint(b2Vec2(0.0f, static_cast<float>(-limb.link_length_m[kNumJoints - 1])));
    foot->ApplyForce(b2Vec2(0.0f, static_cast<float>(-dynamics.endpoint_weight_n())), tip, true);
  }

  world->Step(static_cast<float>(h_s), sim.velocity_iterations, sim.position_iterations);
  tau_sum += tau.motor_nm;

  // What touched during this sub-step.
  for (b2Contact* c = world->GetContactList(); c != nullptr; c = c->GetNext()) {
    if (!c->IsTouching() || !c->IsEnabled()) continue;
    uintptr_t a = c->GetFixtureA()->GetUserData().pointer;
    uintptr_t b = c->GetFixtureB()->GetUserData().pointer;
    if (a > b) std::swap(a, b);
    if (a >= kTagLink0) {
      contacts.self = true;  // the filter lets only links 1 and 3 meet
    } else if (b >= kTagLink0) {
      const int link = static_cast<int>(b - kTagLink0);
      (a == kTagGround ? contacts.ground : contacts.ramp)[link] = true;
    }
  }
  ReadJoints(q, omega);
  for (int i = 0; i < kNumJoints; ++i) {
    if (q[i] <= lower_rad[i] + limit_tolerance_rad || q[i] >= upper_rad[i] - limit_tolerance_rad) {
      at_limit[i] = true;
    }
  }
}

void SimLimb::Impl::ControlStep() {
  JointVector tau_sum = JointVector::Zero();
  Contacts contacts;
  std::array<bool, kNumJoints> at_limit{};
  for (int k = 0; k < sim.substeps; ++k) {
    // A queued command acts from the first sub-step that starts at or after its time.
    const double t = state.t_s + k * h_s;
    while (!queue.empty() && queue.front().t_act_s <= t + 0.5 * h_s) {
      active = queue.front().commands;
      queue.pop_front();
    }
    ImpedanceCommands commands = active;
    for (int i = 0; i < kNumJoints; ++i) {
      if (mode[i] == JointMode::kImpedance) commands[i] = impedance[i];
    }
    SubStep(commands, tau_sum, contacts, at_limit);
    if (cyclic_feedback()) {
      JointVector q, omega;
      ReadJoints(q, omega);
      feedback.Sample(t + h_s, q, omega);
    }
  }

  LimbState& s = state;
  s.t_s += sim.control_period_s;
  ReadJoints(s.q_rad, s.omega_rad_s);
  s.tau_nm = tau_sum / sim.substeps;
  s.p_W_m = ForwardKinematics(limb, s.q_rad);
  s.contacts = contacts;
  s.at_limit = at_limit;
  s.interference = Interference::kNone;
  const bool link_on_terrain =
      contacts.ground[0] || contacts.ground[1] || contacts.ramp[0] || contacts.ramp[1];
  if (!AllFinite(s)) {
    s.interference = Interference::kNotFinite;
  } else if (link_on_terrain) {
    s.interference = Interference::kLinkOnTerrain;
  } else if (contacts.self) {
    s.interference = Interference::kSelfContact;
  } else if (std::any_of(at_limit.begin(), at_limit.end(), [](bool b) { return b; })) {
    s.interference = Interference::kJointLimit;
  }
  Measure();
}

void SimLimb::Impl::Measure() {
  Measurement& m = state.measured;
  const CyclicFeedback::Estimate truth =
      cyclic_feedback() ? feedback.Received(state.t_s)
                        : CyclicFeedback::Estimate{state.q_rad, state.omega_rad_s};
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < kNumJoints; ++i) {
    // Both draws always happen, so the noise's sequence does not depend on its size.
    const double n_q = unit(noise_rng);
    const double n_w = unit(noise_rng);
    const JointReading reading = wire->ReadingOverTheWire(
        motor, i,
        {truth.q_rad[i] + angle_noise_rad * n_q, truth.omega_rad_s[i] + velocity_noise_rad_s * n_w,
         state.tau_nm[i]});
    m.q_rad[i] = reading.q_rad;
    m.omega_rad_s[i] = reading.omega_rad_s;
  }
  m.endpoint_W_m = ForwardKinematics(limb, m.q_rad)[kNumJoints];
}

void SimLimb::Impl::QueueCommand() {
  const Measurement& m = state.measured;
  const JointVector unbounded = JointVector::Constant(std::numeric_limits<double>::infinity());
  ImpedanceCommands commands =
      reference ? controller.Follow(*reference, m.q_rad, -unbounded, unbounded)
                : controller.Step(omega_cmd, m.q_rad, model.BiasTorques(m.q_rad, m.omega_rad_s),
                                  -unbounded, unbounded);
  for (int i = 0; i < kNumJoints; ++i)
    commands[i] = wire->CommandOverTheWire(motor, i, commands[i]);
  queue.push_back({state.t_s + plant_motor.latency_s, commands});
}

SimLimb::SimLimb(const SimConfig& sim, const LimbConfig& limb, const LoadConfig& load,
                 const TerrainConfig& terrain, const MotorConfig& motor,
                 std::shared_ptr<const WireModel> wire, const SensorConfig& sensor) {
  base::Check(sim, "sim");
  base::Check(limb, "limb");
  base::Check(load, "load");
  base::Check(terrain, "terrain");
  base::Check(motor, "motor");
  base::Check(sensor, "sensor");
  base::CheckRule([&] { CheckSimFitsLimb(sim, limb); },
                  base::KeyMap().Add("sim", sim).Add("limb", limb));
  impl_ = std::make_unique<Impl>(sim, limb, load, terrain, motor, std::move(wire), sensor);
  Impl& m = *impl_;
  m.h_s = sim.control_period_s / sim.substeps;
  for (int i = 0; i < kNumJoints; ++i) {
    m.lower_rad[i] = limb.joint_lower_deg[i] * kDegToRad;
    m.upper_rad[i] = limb.joint_upper_deg[i] * kDegToRad;
  }
  m.limit_tolerance_rad = sim.limit_tolerance_deg * kDegToRad;
  m.ApplyVariation();
  m.BuildWorld();
  // At rest in the middle of the joint ranges (clear of the ground for the paper rig; q = 0 would
  // put the foot 8 cm into it). No settling: an attempt starts with Reset.
  m.Pose(0.5 * (m.lower_rad + m.upper_rad));
  m.ReadJoints(m.state.q_rad, m.state.omega_rad_s);
  m.state.p_W_m = ForwardKinematics(m.limb, m.state.q_rad);
  m.state.MeasureExactly();
  m.controller.Reset(m.state.q_rad);
}

SimLimb::~SimLimb() = default;

void SimLimb::Reset(const JointVector& q_home_rad) {
  Impl& m = *impl_;
  if (!q_home_rad.allFinite()) throw std::runtime_error("SimLimb::Reset: q_home is not finite");
  for (int i = 0; i < kNumJoints; ++i) {
    if (q_home_rad[i] < m.lower_rad[i] || q_home_rad[i] > m.upper_rad[i]) {
      std::ostringstream msg;
      msg << "SimLimb::Reset: q_home[" << i << "] = " << q_home_rad[i] / kDegToRad
          << " deg is outside the joint limits [" << m.limb.joint_lower_deg[i] << ", "
          << m.limb.joint_upper_deg[i] << "] deg";
      throw std::runtime_error(msg.str());
    }
  }
  // A fresh world makes the attempt independent of the limb's history (Box2D's warm-start impulses,
  // contact and broad-phase order), and costs ~6 µs next to the settling's ~30 µs per step. A NaN
  // poisons those impulses, so it forces a rebuild either way; so does a new variation, which may
  // change the links' masses.
  if (m.sim.reset_rebuilds_world || !AllFinite(m.state) || m.variation_changed) {
    m.ApplyVariation();
    m.BuildWorld();
    m.variation_changed = false;
  }
  m.Pose(q_home_rad);
  m.state = LimbState{};
  m.ReadJoints(m.state.q_rad, m.state.omega_rad_s);
  m.state.p_W_m = ForwardKinematics(m.limb, m.state.q_rad);
  m.state.MeasureExactly();
  m.mode.fill(JointMode::kHost);
  m.omega_cmd.setZero();
  m.reference.reset();
  // The motors start under a hold command at once: nothing was in flight before the reset.
  m.controller.Reset(q_home_rad);
  m.drives.Reset();
  m.feedback.Restart(m.state.q_rad, m.state.omega_rad_s);
  m.queue.clear();
  m.QueueCommand();
  m.active = m.queue.front().commands;
  m.queue.clear();
  // Settle under a hold command: joint impulses and contacts warm up, the pose stays put.
  for (int k = 0; k < m.sim.settle_steps; ++k) Advance();
  m.state.t_s = 0.0;
  if (m.cyclic_feedback()) {
    // The estimates' clock restarts with the attempt's: the host holds the settled state.
    m.feedback.Restart(m.state.q_rad, m.state.omega_rad_s);
    m.Measure();
  }
}

void SimLimb::Command(const JointVector& omega_cmd_rad_s) {
  Impl& m = *impl_;
  const double limit = m.limb.velocity_limit_rad_s;
  for (int i = 0; i < kNumJoints; ++i) {
    if (m.mode[i] != JointMode::kHost || m.reference) {
      // Entering velocity mode: the position reference starts where the joint is measured.
      m.mode[i] = JointMode::kHost;
      m.controller.ResetJoint(i, m.state.measured.q_rad[i]);
    }
    // NaN commands become 0 (std::clamp would pass them through).
    const double w = std::isfinite(omega_cmd_rad_s[i]) ? omega_cmd_rad_s[i] : 0.0;
    m.omega_cmd[i] = std::clamp(w, -limit, limit);
  }
  m.reference.reset();
}

void SimLimb::CommandReference(const JointReference& reference) {
  Impl& m = *impl_;
  // The controller's numbers go out over the wire as bounded fixed point: a non-finite one is a
  // bug.
  GAITLAB_DEMAND(reference.q_rad.allFinite() && reference.omega_rad_s.allFinite() &&
                 reference.tau_ff_nm.allFinite());
  const double limit = m.limb.velocity_limit_rad_s;
  m.mode.fill(JointMode::kHost);
  m.reference = reference;
  m.reference->omega_rad_s = reference.omega_rad_s.cwiseMax(-limit).cwiseMin(limit);
}

void SimLimb::SetVariation(const PlantVariation& variation) {
  impl_->variation = variation;
  impl_->variation_changed = true;
  impl_->noise_rng.seed(variation.noise_seed);
}

void SimLimb::SetImpedance(int joint, const ImpedanceCommand& command) {
  GAITLAB_DEMAND(joint >= 0 && joint < kNumJoints);
  // The frames the emulator decodes carry bounded fixed-point fields: a non-finite one is a bug.
  GAITLAB_DEMAND(std::isfinite(command.p_ref_rad) && std::isfinite(command.omega_ref_rad_s) &&
                 std::isfinite(command.kp_nm_per_rad) && std::isfinite(command.kd_nm_s_per_rad) &&
                 std::isfinite(command.tau_ff_nm));
  GAITLAB_DEMAND(command.kp_nm_per_rad >= 0 && command.kd_nm_s_per_rad >= 0);
  impl_->mode[joint] = JointMode::kImpedance;
  impl_->impedance[joint] = command;
}

void SimLimb::Advance() {
  Impl& m = *impl_;
  // The host's law runs once per control step on the latest readings, for the command held.
  if (std::any_of(m.mode.begin(), m.mode.end(),
                  [](JointMode mode) { return mode == JointMode::kHost; })) {
    m.QueueCommand();
  }
  m.ControlStep();
}

const LimbState& SimLimb::state() const {
  return impl_->state;
}
double SimLimb::control_period_s() const {
  return impl_->sim.control_period_s;
}

void SimLimb::PlaceRamp(std::optional<RampPlacement> ramp) {
  Impl& m = *impl_;
  m.ramp = ramp;
  if (ramp) {
    m.ramp_body->SetTransform(b2Vec2(static_cast<float>(ramp->x0_m), 0.0f), 0.0f);
    m.ramp_body->SetEnabled(true);
  } else {
    m.ramp_body->SetEnabled(false);
  }
}

const std::optional<RampPlacement>& SimLimb::ramp() const {
  return impl_->ramp;
}
const LimbDynamics& SimLimb::dynamics() const {
  return impl_->dynamics;
}
const MotorConfig& SimLimb::motor() const {
  return impl_->plant_motor;
}
const LimbConfig& SimLimb::limb_config() const {
  return impl_->limb;
}

double SimLimb::contact_rest_height_m() const {
  return impl_->sim.terrain_skin_m;
}

std::array<Eigen::Vector2d, kNumJoints + 1> SimLimb::BodyPositionsForTest() const {
  const Impl& m = *impl_;
  std::array<Eigen::Vector2d, kNumJoints + 1> p{};
  p[0] = FromB2(m.joints[0]->GetAnchorA());
  for (int i = 1; i < kNumJoints; ++i) p[i] = FromB2(m.links[i]->GetPosition());
  p[kNumJoints] = FromB2(m.links[kNumJoints - 1]->GetWorldPoint(
      b2Vec2(0.0f, static_cast<float>(-m.limb.link_length_m[kNumJoints - 1]))));
  return p;
}

}  // namespace sim2d::box2d
