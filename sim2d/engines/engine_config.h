#pragma once
/// Which physics engine simulates the limb: the experiment file's `sim.engine`. A config struct
/// only (experiment files and --list-keys read it without any engine); its allowed values are the
/// names of the engines' table (engines.cpp), the one list of engines.

#include <span>
#include <string>
#include <string_view>

#include "base/fields.h"

namespace sim2d::engines {

/// The engines' names in the table's order: the allowed values of `sim.engine`.
std::span<const std::string_view> EngineNames();

/// Described in the experiment's `sim` section, beside sim2d::SimConfig's engine-neutral keys.
struct EngineConfig {
  /// The table's first row: box2d.
  std::string name{EngineNames().front()};

  template <class V>
  void Describe(V& v) {
    v.Choice("engine", name, EngineNames(), "physics engine that simulates the limb");
  }
};

}  // namespace sim2d::engines
