#pragma once
/// The limb's physical description (docs/design.md §3): the experiment file's `limb`, `load` and
/// `terrain` sections. The defaults are the paper rig's; each field's key, unit, range and doc line
/// are its Describe line (base/fields.h).

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "base/fields.h"

namespace sim2d {

/// Geometry, masses and joint ranges of the three-link limb (hip → foot).
struct LimbConfig {
  std::array<double, 3> link_length_m{0.20, 0.20, 0.08};
  std::array<double, 3> link_mass_kg{0.6, 0.4, 0.2};
  double hip_height_m{0.40};
  std::array<double, 3> joint_lower_deg{-90.0, -165.0, -120.0};
  std::array<double, 3> joint_upper_deg{120.0, 5.0, 120.0};
  double velocity_limit_rad_s{5.0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("link_length_m", link_length_m, "m", Range::LeftOpen(0, 2),
            "link lengths hip→knee, knee→ankle, ankle→endpoint");
    v.Field("link_mass_kg", link_mass_kg, "kg", Range::LeftOpen(0, 50),
            "link masses (uniform rods, motor housings included)");
    v.Field("hip_height_m", hip_height_m, "m", Range::LeftOpen(0, 5),
            "height of the hip joint J1 above the ground line");
    v.Field("joint_lower_deg", joint_lower_deg, "deg", Range::Closed(-180, 180),
            "lower joint limits q1, q2, q3");
    v.Field("joint_upper_deg", joint_upper_deg, "deg", Range::Closed(-180, 180),
            "upper joint limits q1, q2, q3");
    v.Field("velocity_limit_rad_s", velocity_limit_rad_s, "rad/s", Range::LeftOpen(0, 100),
            "largest joint speed a command may ask for");
  }
  /// Each lower joint limit below its upper one. @throws base::RuleBroken.
  void Validate() const;
};

/// The external load carried at the endpoint.
struct LoadConfig {
  double mass_kg{0.0};
  std::string mode{"fused"};
  /// What the controllers' model assumes (the feed-forward, the IK baseline's statics): a payload
  /// they misjudge can be simulated. On the real limb the model is all there is. NaN: the true
  /// mass_kg.
  double model_mass_kg{std::numeric_limits<double>::quiet_NaN()};

  template <class V>
  void Describe(V& v) {
    v.Field("mass_kg", mass_kg, "kg", base::Range::Closed(0, 50), "payload mass at the endpoint");
    v.Choice(
        "mode", mode, {"fused", "force"},
        "fused: mass and inertia fused into link 3 (a point mass at the endpoint); force: only "
        "m·g at the endpoint, no inertia");
    v.Field("model_mass_kg", model_mass_kg, "kg", base::Range{0, 50, false, false, true},
            "the payload the controllers' model assumes (.nan: the true load.mass_kg)");
  }

  /// The load as the controllers' model has it.
  LoadConfig Modelled() const {
    LoadConfig model = *this;
    if (!std::isnan(model_mass_kg)) model.mass_kg = model_mass_kg;
    return model;
  }
};

/// The ground and the ramp obstacle.
struct TerrainConfig {
  /// The smallest ramp height and slope run, m: Box2D's linear slop.
  static constexpr double kMinRampSize_m = 0.005;

  double gravity_m_s2{9.81};
  double ramp_base_m{0.10};
  double ramp_height_m{0.03};
  double ramp_run_m{0.03};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("gravity_m_s2", gravity_m_s2, "m/s²", Range::Closed(0, 50), "gravity along −y");
    // At least Box2D's linear slop (SimLimb::kLinearSlop_m, 5 mm): a smaller ramp lies within
    // the contact tolerance, and its polygon degenerates (Box2D aborts building it).
    v.Field("ramp_base_m", ramp_base_m, "m", Range::Closed(2 * kMinRampSize_m, 1),
            "ramp base length along x");
    v.Field("ramp_height_m", ramp_height_m, "m", Range::Closed(kMinRampSize_m, 0.5),
            "ramp height (at least 5 mm, Box2D's contact tolerance)");
    v.Field("ramp_run_m", ramp_run_m, "m", Range::Closed(kMinRampSize_m, 0.5),
            "horizontal run of each of the ramp's slopes (at most half the base, at least 5 mm)");
  }
  /// The two slopes fit in the base. @throws base::RuleBroken.
  void Validate() const;
};

}  // namespace sim2d
