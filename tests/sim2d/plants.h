#pragma once
/// The plants the engine-neutral tests run against, each by name: the Box2D engine through the one
/// factory (sim2d::engines::MakePlant, `sim.engine: box2d`) and the test plant
/// (tests/sim2d/joint_plant.h), both on the test wire (tests/sim2d/test_wire.h: sim2d knows no
/// motor protocol). A test suite over plants is parameterised on PlantMaker.

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "sim2d/engines/engines.h"
#include "sim2d/plant.h"

#include "tests/sim2d/joint_plant.h"
#include "tests/sim2d/test_wire.h"

namespace sim2d::testing {

struct PlantMaker {
  std::string name;
  std::function<std::unique_ptr<Plant>(const SimConfig&, const LimbConfig&, const LoadConfig&,
                                       const TerrainConfig&, const MotorConfig&,
                                       std::shared_ptr<const WireModel>, const SensorConfig&)>
      make;

  /// The plant on the test wire.
  std::unique_ptr<Plant> operator()(const SimConfig& sim, const LimbConfig& limb,
                                    const LoadConfig& load, const TerrainConfig& terrain,
                                    const MotorConfig& motor,
                                    const SensorConfig& sensor = {}) const {
    return make(sim, limb, load, terrain, motor, MakeTestWire(), sensor);
  }
  friend std::ostream& operator<<(std::ostream& out, const PlantMaker& m) { return out << m.name; }
};

inline std::vector<PlantMaker> AllPlants() {
  return {
      {"box2d",
       [](const SimConfig& sim, const LimbConfig& limb, const LoadConfig& load,
          const TerrainConfig& terrain, const MotorConfig& motor,
          std::shared_ptr<const WireModel> wire, const SensorConfig& sensor) {
         return engines::MakePlant(engines::EngineConfig{}, sim, limb, load, terrain, motor,
                                   std::move(wire), sensor);
       }},
      {"joint_plant",
       [](const SimConfig& sim, const LimbConfig& limb, const LoadConfig& load,
          const TerrainConfig& terrain, const MotorConfig& motor,
          std::shared_ptr<const WireModel> wire,
          const SensorConfig& sensor) -> std::unique_ptr<Plant> {
         return std::make_unique<JointPlant>(sim, limb, load, terrain, motor, std::move(wire),
                                             sensor);
       }},
  };
}

/// gtest's name of a plant's instantiation.
inline std::string PlantName(const ::testing::TestParamInfo<PlantMaker>& info) {
  return info.param.name;
}

}  // namespace sim2d::testing
