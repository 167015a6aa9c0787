#pragma once
/// A simulated limb (docs/design.md §2, §3): the `Limb` the task drives, with what only a
/// simulation has. The Box2D limb (sim2d/box2d/, `sim.engine: box2d`) implements it; every caller
/// holds a `Plant`, made by sim2d::engines::MakePlant from the experiment's `sim.engine`, so a
/// second engine is a folder beside sim2d/box2d/ and one line of the engines' table.
///
/// The configs a plant is built from (`sim`, `sensor`, PlantVariation) are in sim2d/sim_config.h,
/// apart from any engine. A plant is also given the motors' wire (sim2d::WireModel, the protocol's
/// resolutions): it quantises its commands and readings through it, and names no protocol.

#include <optional>

#include "sim2d/dynamics.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"
#include "sim2d/sim_config.h"
#include "sim2d/wire_model.h"

namespace sim2d {

/// A simulated limb. Reset is deterministic: the same configs, variation and home posture give the
/// same states under the same commands, whatever the plant did before (docs/design.md §10).
/// Joints are in velocity mode after construction, Reset and Command; SetImpedance puts one joint
/// under a raw motor command until the next Command or Reset.
class Plant : public Limb {
 public:
  /// Changes the plant from the next Reset on (domain randomisation), and reseeds the sensors'
  /// noise from variation.noise_seed.
  virtual void SetVariation(const PlantVariation& variation) = 0;
  /// Puts joint (0-based) under the motor's law with this command at once (no latency, no
  /// quantising: the motor emulator passes what came over its own wire). Held until replaced, or
  /// until Command or Reset. The command's fields are finite, its gains at least 0 (demanded).
  virtual void SetImpedance(int joint, const ImpedanceCommand& command) = 0;

  /// The true mechanics of this limb and load (what the engine integrates, variation included).
  virtual const LimbDynamics& dynamics() const = 0;
  /// The motors as they act now (variation included).
  virtual const MotorConfig& motor() const = 0;
  virtual const LimbConfig& limb_config() const = 0;
  /// The ramp in place, if any (PlaceRamp's).
  virtual const std::optional<RampPlacement>& ramp() const = 0;
};

}  // namespace sim2d
