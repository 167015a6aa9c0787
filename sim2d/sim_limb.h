#pragma once
/// The Box2D limb (DESIGN §2): three capsule links on revolute joints, a ground edge and an
/// optional ramp, driven by the MIT-law actuator of sim2d/actuator.h. No Box2D type appears here
/// (pimpl).

#include <array>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "sim2d/actuator.h"
#include "sim2d/dynamics.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"

namespace sim2d {

/// How the world is stepped and how the links collide. Keys of the experiment file's `sim` section.
struct SimConfig {
  /// Control period: one Command is held for this long, s. Range (0, 0.1].
  double control_period_s = 0.01;
  /// World steps per control step (sub-step h = control_period_s / substeps). Range [1, 1000].
  int substeps = 10;
  /// Box2D velocity iterations per world step. Range [1, 100].
  int velocity_iterations = 10;
  /// Box2D position iterations per world step. Range [1, 100].
  int position_iterations = 3;
  /// Control steps the limb holds its pose after a Reset before time restarts at 0. With the bias
  /// feed-forward the first step after a re-pose already holds to 2e-5 N·m, so a few suffice;
  /// without it a 7 kg payload rings down on the servo gains for ~50 steps. Range [0, 1000].
  int settle_steps = 10;
  /// Radius of each link's collision capsule around its axis, m. The foot's capsule ends at the
  /// endpoint: the endpoint is the foot's tip. Range (0, 0.05], below half the foot's length.
  double link_radius_m = 0.004;
  /// Collision skin of the ground and the ramp (Box2D's shape radius), m. A surface stops the foot
  /// this far above it (measured 1.99 mm at the default): Box2D's contacts act from the skin's edge
  /// and do not sink into it. Box2D's own default, 1 cm, would rest the foot on the 10 mm stance
  /// line. Range [0, 0.02].
  double terrain_skin_m = 0.002;
  /// Coulomb friction coefficient between links and terrain. Range [0, 2].
  double friction = 0.6;
  /// A joint within this angle of a limit counts as at the limit, degrees. Range [0, 10].
  double limit_tolerance_deg = 0.5;
  /// Reset builds a fresh Box2D world (then poses and settles the limb) instead of re-posing the
  /// old one: the attempt then does not depend on the limb's history (a re-posed world carries
  /// warm-start impulses and contact order over, and diverged from a fresh one after ~30 steps).
  /// Measured: building costs ~6 µs, a settle step ~30 µs.
  bool reset_rebuilds_world = true;
  /// The velocity servo (gains, feed-forward).
  ActuatorConfig actuator;

  /// @throws std::invalid_argument naming the field (sim.*) and its allowed range.
  void Validate() const;
};

/// The simulated limb. Joints are in velocity mode after construction, Reset and Command;
/// SetImpedance puts one joint under a raw MIT command until the next Command or Reset.
class SimLimb final : public Limb {
 public:
  /// Validates every config and poses the limb at rest mid-range; call Reset to start an attempt.
  /// @throws std::invalid_argument naming the offending field.
  SimLimb(const SimConfig& sim, const LimbConfig& limb, const LoadConfig& load,
          const TerrainConfig& terrain);
  ~SimLimb() override;
  SimLimb(const SimLimb&) = delete;
  SimLimb& operator=(const SimLimb&) = delete;

  /// Poses the limb at q_home at rest (in a fresh world if reset_rebuilds_world), holds it for
  /// settle_steps, restarts time at 0. The ramp stays where it was placed.
  /// @throws std::runtime_error if q_home is not finite or outside the joint limits.
  void Reset(const JointVector& q_home_rad) override;
  /// Velocity mode for all joints; each speed clamped to ±velocity_limit_rad_s.
  void Command(const JointVector& omega_cmd_rad_s) override;
  /// Puts joint (0-based) under the MIT law with this command, as the motor emulator does; the
  /// torque is clamped to the torque limit. Held until replaced, or until Command or Reset.
  void SetImpedance(int joint, const ImpedanceCommand& command);
  void Advance() override;
  const LimbState& state() const override;
  double control_period_s() const override;
  void PlaceRamp(std::optional<RampPlacement> ramp) override;
  /// The ramp in place, if any.
  const std::optional<RampPlacement>& ramp() const;

  /// The reference mechanics of this limb and load (the actuator's model).
  const LimbDynamics& dynamics() const;
  const SimConfig& sim_config() const;
  const LimbConfig& limb_config() const;
  const LoadConfig& load_config() const;
  const TerrainConfig& terrain_config() const;
  /// Height above a surface at which a vertical foot's endpoint comes to rest on it, m.
  double contact_rest_height_m() const;

  /// For tests: the hip anchor, then where the Box2D bodies put the knee, the ankle and the
  /// endpoint (each link body's upper joint and the foot's tip), W, m.
  std::array<Eigen::Vector2d, kNumJoints + 1> BodyPositionsForTest() const;

  /// Box2D's linear slop (b2_linearSlop): contacts settle this far into their skins, m.
  static constexpr double kLinearSlop_m = 0.005;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sim2d
