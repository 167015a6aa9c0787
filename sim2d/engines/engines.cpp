#include "sim2d/engines/engines.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <utility>

#include "base/demand.h"
#include "sim2d/box2d/sim_limb.h"

namespace sim2d::engines {
namespace {

using Maker = std::unique_ptr<Plant> (*)(const SimConfig&, const LimbConfig&, const LoadConfig&,
                                         const TerrainConfig&, const MotorConfig&,
                                         std::shared_ptr<const WireModel>, const SensorConfig&);

template <class Engine>
std::unique_ptr<Plant> Make(const SimConfig& sim, const LimbConfig& limb, const LoadConfig& load,
                            const TerrainConfig& terrain, const MotorConfig& motor,
                            std::shared_ptr<const WireModel> wire, const SensorConfig& sensor) {
  return std::make_unique<Engine>(sim, limb, load, terrain, motor, std::move(wire), sensor);
}

struct Row {
  std::string_view name;
  Maker make;
};

// The engines: one row each, the first the default (EngineConfig::name). Their names are
// sim.engine's allowed values.
constexpr std::array kEngines{
    Row{"box2d", &Make<box2d::SimLimb>},
};

constexpr std::array<std::string_view, kEngines.size()> kNames = [] {
  std::array<std::string_view, kEngines.size()> names{};
  for (std::size_t i = 0; i < kEngines.size(); ++i) names[i] = kEngines[i].name;
  return names;
}();

}  // namespace

std::span<const std::string_view> EngineNames() {
  return kNames;
}

std::unique_ptr<Plant> MakePlant(const EngineConfig& engine, const SimConfig& sim,
                                 const LimbConfig& limb, const LoadConfig& load,
                                 const TerrainConfig& terrain, const MotorConfig& motor,
                                 std::shared_ptr<const WireModel> wire,
                                 const SensorConfig& sensor) {
  base::Check(engine, "sim");  // refuses a name outside the table
  const auto* row = std::find_if(kEngines.begin(), kEngines.end(),
                                 [&engine](const Row& r) { return r.name == engine.name; });
  GAITLAB_DEMAND(row != kEngines.end());
  return row->make(sim, limb, load, terrain, motor, std::move(wire), sensor);
}

}  // namespace sim2d::engines
