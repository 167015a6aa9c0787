#pragma once
/// What a simulated limb is built from besides the limb's description (sim2d/limb_config.h): how
/// the world is stepped (`sim`), the sensors' noise (`sensor`), and training's domain
/// randomisation (`randomize`, drawn into a PlantVariation per attempt). Config structs only:
/// experiment files and --list-keys read them without the simulation.

#include <array>
#include <cstdint>
#include <random>

#include "base/fields.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"

namespace sim2d {

/// How the world is stepped and how the links collide: the experiment file's `sim` section.
struct SimConfig {
  double control_period_s{0.01};
  /// The sub-step is h = control_period_s / substeps.
  int substeps{10};
  int velocity_iterations{10};
  int position_iterations{3};
  /// With the bias feed-forward the first step after a re-pose already holds to 2e-5 N·m, so a few
  /// suffice; without it a 7 kg payload rings down on the servo gains for ~50 steps.
  int settle_steps{10};
  /// The foot's capsule ends at the endpoint: the endpoint is the foot's tip.
  double link_radius_m{0.004};
  /// A surface stops the foot this far above it (measured 1.99 mm at the default): Box2D's contacts
  /// act from the skin's edge and do not sink into it. Box2D's own default, 1 cm, would rest the
  /// foot on the 10 mm stance line.
  double terrain_skin_m{0.002};
  double friction{0.6};
  double limit_tolerance_deg{0.5};
  /// A re-posed world carries warm-start impulses and contact order over, and diverged from a fresh
  /// one after ~30 steps. Measured: building costs ~6 µs, a settle step ~30 µs.
  bool reset_rebuilds_world{true};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("control_period_s", control_period_s, "s", Range::LeftOpen(0, 0.1),
            "control period: one command is held this long");
    v.Field("substeps", substeps, "1", Range::Closed(1, 1000),
            "Box2D world steps per control step");
    v.Field("velocity_iterations", velocity_iterations, "1", Range::Closed(1, 100),
            "Box2D velocity iterations per world step");
    v.Field("position_iterations", position_iterations, "1", Range::Closed(1, 100),
            "Box2D position iterations per world step");
    v.Field("settle_steps", settle_steps, "1", Range::Closed(0, 1000),
            "control steps the limb holds its pose after a reset");
    v.Field("link_radius_m", link_radius_m, "m", Range::LeftOpen(0, 0.05),
            "radius of each link's collision capsule");
    v.Field("terrain_skin_m", terrain_skin_m, "m", Range::Closed(0, 0.02),
            "collision skin of the ground and the ramp");
    v.Field("friction", friction, "1", Range::Closed(0, 2),
            "Coulomb friction between links and terrain");
    v.Field("limit_tolerance_deg", limit_tolerance_deg, "deg", Range::Closed(0, 10),
            "a joint this close to a limit counts as at the limit");
    v.Flag("reset_rebuilds_world", reset_rebuilds_world,
           "rebuild the Box2D world at every reset (attempts independent of the limb's history)");
  }
};

/// The noise on what the simulated sensors report, before the reply's quantisation: the
/// experiment file's `sensor` section. A real rotor encoder jitters by a count or two (1e-4 rad at
/// the joint) and its speed, differentiated over 1 ms, by 0.02–0.06 rad/s.
struct SensorConfig {
  double angle_noise_rad{0.0};
  double velocity_noise_rad_s{0.0};

  template <class V>
  void Describe(V& v) {
    v.Field("angle_noise_rad", angle_noise_rad, "rad", base::Range::Closed(0, 0.1),
            "standard deviation of the noise on each measured joint angle");
    v.Field("velocity_noise_rad_s", velocity_noise_rad_s, "rad/s", base::Range::Closed(0, 10),
            "standard deviation of the noise on each measured joint speed");
  }
};

struct VariedPlant;

/// A change to the simulated plant for one attempt (domain randomisation); SetVariation applies it
/// from the next Reset on. The default changes nothing.
struct PlantVariation {
  double payload_scale = 1.0;        ///< the true payload per load.mass_kg
  double model_payload_scale = 1.0;  ///< the controller model's payload per its own nominal value
  std::array<double, kNumJoints> link_mass_scale{1.0, 1.0, 1.0};
  double friction_scale = 1.0;              ///< on the motors' Coulomb and viscous friction
  double torque_scale = 1.0;                ///< on motor.torque_scale
  double extra_latency_s = 0.0;             ///< added to motor.latency_s
  double extra_angle_noise_rad = 0.0;       ///< added to sensor.angle_noise_rad
  double extra_velocity_noise_rad_s = 0.0;  ///< added to sensor.velocity_noise_rad_s
  std::uint64_t noise_seed = 0;             ///< seeds the sensors' noise

  /// The plant an attempt simulates under this variation, whatever the engine.
  VariedPlant Apply(const LimbConfig& limb, const LoadConfig& load, const MotorConfig& motor,
                    const SensorConfig& sensor) const;
};

/// A PlantVariation applied to the configured limb, load, motors and sensors.
struct VariedPlant {
  LimbConfig limb;                    ///< the links' masses scaled
  LoadConfig load;                    ///< the true payload scaled
  LoadConfig model_load;              ///< the controller model's payload (load.Modelled()) scaled
  MotorConfig motor;                  ///< friction and torque scaled, latency added
  double angle_noise_rad = 0.0;       ///< sensor.angle_noise_rad plus the extra
  double velocity_noise_rad_s = 0.0;  ///< sensor.velocity_noise_rad_s plus the extra
};

/// The foot's tip cap fits on the foot: sim.link_radius_m below half of the foot's length.
/// @throws base::RuleBroken.
void CheckSimFitsLimb(const SimConfig& sim, const LimbConfig& limb);

/// Domain randomisation: each range [lo, hi] is drawn uniformly at every training attempt, from a
/// seed stream of the run's seed and the attempt's number (so a resumed run draws the same). The
/// experiment file's `randomize` section; [1, 1] and [0, 0], the defaults, change nothing.
struct RandomizeConfig {
  std::array<double, 2> payload_scale{1.0, 1.0};
  std::array<double, 2> model_payload_scale{1.0, 1.0};
  /// Drawn for each link apart.
  std::array<double, 2> link_mass_scale{1.0, 1.0};
  std::array<double, 2> friction_scale{1.0, 1.0};
  std::array<double, 2> torque_scale{1.0, 1.0};
  std::array<double, 2> latency_s{0.0, 0.0};
  std::array<double, 2> angle_noise_rad{0.0, 0.0};
  std::array<double, 2> velocity_noise_rad_s{0.0, 0.0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("payload_scale", payload_scale, "1", Range::Closed(0, 10),
            "true payload per load.mass_kg, [lo, hi]");
    v.Field("model_payload_scale", model_payload_scale, "1", Range::Closed(0, 10),
            "the controller model's payload per its nominal, [lo, hi]");
    v.Field("link_mass_scale", link_mass_scale, "1", Range::LeftOpen(0, 10),
            "each link's mass per limb.link_mass_kg, [lo, hi]");
    v.Field("friction_scale", friction_scale, "1", Range::Closed(0, 100),
            "the motors' friction per motor.*_friction_*, [lo, hi]");
    v.Field("torque_scale", torque_scale, "1", Range::Closed(0.1, 10),
            "true torque per commanded torque, times motor.torque_scale, [lo, hi]");
    v.Field("latency_s", latency_s, "s", Range::Closed(0, 0.1),
            "added to motor.latency_s, [lo, hi]");
    v.Field("angle_noise_rad", angle_noise_rad, "rad", Range::Closed(0, 0.1),
            "added to sensor.angle_noise_rad, [lo, hi]");
    v.Field("velocity_noise_rad_s", velocity_noise_rad_s, "rad/s", Range::Closed(0, 10),
            "added to sensor.velocity_noise_rad_s, [lo, hi]");
  }
  /// Each range's low end at most its high end. @throws base::RuleBroken.
  void Validate() const;

  /// One attempt's plant, and its sensor noise's seed.
  PlantVariation Draw(std::mt19937_64& rng) const;

  /// These ranges narrowed around the nominal plant to `width` ∈ [0, 1] of their extent: [lo, hi]
  /// becomes [n + width·(lo − n), n + width·(hi − n)], n the nominal value (1 for a scale, 0 for
  /// an addition) clamped into [lo, hi]. 1 gives the ranges unchanged, 0 the point n. A
  /// curriculum widens them as the policy succeeds.
  RandomizeConfig Narrowed(double width) const;
};

}  // namespace sim2d
