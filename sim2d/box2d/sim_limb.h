#pragma once
/// The Box2D limb (docs/design.md §3), `sim.engine: box2d`: three capsule links on revolute joints,
/// a ground edge and an optional ramp, driven by the motors of sim2d/motor.h. No Box2D type appears
/// here (pimpl); Box2D is private to the target sim2d_box2d. Callers hold a sim2d::Plant
/// (sim2d::engines::MakePlant); the Box2D tests hold this class for what only Box2D has.

#include <array>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "sim2d/dynamics.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"
#include "sim2d/plant.h"
#include "sim2d/sim_config.h"
#include "sim2d/wire_model.h"

namespace sim2d::box2d {

/// The simulated limb on Box2D. Joints are in velocity mode after construction, Reset and Command,
/// under the controller's reference after CommandReference; SetImpedance puts one joint under a
/// raw motor command until the next Command, CommandReference or Reset.
class SimLimb final : public Plant {
 public:
  /// Checks every config (base::Check) and poses the limb at rest mid-range; call Reset to start
  /// an attempt. Commands and readings cross `wire` (the motors' protocol) when motor.quantize;
  /// demands a `wire`. @throws base::InvalidField naming the offending key.
  SimLimb(const SimConfig& sim, const LimbConfig& limb, const LoadConfig& load,
          const TerrainConfig& terrain, const MotorConfig& motor,
          std::shared_ptr<const WireModel> wire, const SensorConfig& sensor = {});
  ~SimLimb() override;
  SimLimb(const SimLimb&) = delete;
  SimLimb& operator=(const SimLimb&) = delete;

  /// Poses the limb at q_home at rest (in a fresh world if reset_rebuilds_world), holds it for
  /// settle_steps, restarts time at 0. The ramp stays where it was placed.
  /// @throws std::runtime_error if q_home is not finite or outside the joint limits.
  void Reset(const JointVector& q_home_rad) override;
  /// Velocity mode for all joints; each speed clamped to ±velocity_limit_rad_s and held until the
  /// next Command. At every Advance the host's law (MotorController) turns it into a motor command
  /// from the measured state, through the wire (motor.quantize); that command acts
  /// motor.latency_s later.
  void Command(const JointVector& omega_cmd_rad_s) override;
  /// Every joint under the controller's reference (its speed clamped as Command's), held until
  /// replaced, or until Command or Reset: at every Advance it goes out as the motors' command (the
  /// configured gains) through the wire, motor.latency_s before it acts, as Command's does.
  void CommandReference(const JointReference& reference) override;
  /// Puts joint (0-based) under the motor's law with this command at once (no latency, no
  /// quantising: the motor emulator passes what came over its own wire). Held until replaced, or
  /// until Command or Reset.
  void SetImpedance(int joint, const ImpedanceCommand& command) override;
  /// Changes the plant from the next Reset on (domain randomisation).
  void SetVariation(const PlantVariation& variation) override;
  void Advance() override;
  const LimbState& state() const override;
  double control_period_s() const override;
  void PlaceRamp(std::optional<RampPlacement> ramp) override;
  /// The ramp in place, if any.
  const std::optional<RampPlacement>& ramp() const override;

  /// The true mechanics of this limb and load (what Box2D integrates, variation included).
  const LimbDynamics& dynamics() const override;
  /// The motors as they act now (variation included).
  const MotorConfig& motor() const override;
  const LimbConfig& limb_config() const override;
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

}  // namespace sim2d::box2d
