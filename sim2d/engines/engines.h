#pragma once
/// The one factory of simulated limbs (docs/design.md §2): `sim.engine` names a row of the engines'
/// table (engines.cpp), and that row's maker builds the Plant. Adding an engine is a folder beside
/// sim2d/box2d/ (its Plant, target sim2d_<folder>), one row of that table (and its header's
/// include) and the folder's name in sim2d/CMakeLists.txt: the key's allowed values are the
/// table's names, no second list.

#include <memory>

#include "sim2d/engines/engine_config.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"
#include "sim2d/plant.h"
#include "sim2d/sim_config.h"
#include "sim2d/wire_model.h"

namespace sim2d::engines {

/// The plant of `engine`, built from these configs (the engine's constructor checks them), whose
/// commands and readings cross `wire` (the motors' protocol, hw::MakeMotorProtocol's) when
/// motor.quantize. Demands a `wire`.
/// @throws base::InvalidField naming the offending key (`sim.engine` for a name not in the table).
std::unique_ptr<Plant> MakePlant(const EngineConfig& engine, const SimConfig& sim,
                                 const LimbConfig& limb, const LoadConfig& load,
                                 const TerrainConfig& terrain, const MotorConfig& motor,
                                 std::shared_ptr<const WireModel> wire,
                                 const SensorConfig& sensor = {});

}  // namespace sim2d::engines
