#include "sim2d/sim_config.h"

#include <algorithm>

#include "base/demand.h"

namespace sim2d {

void RandomizeConfig::Validate() const {
  for (const auto* range : {&payload_scale, &model_payload_scale, &link_mass_scale, &friction_scale,
                            &torque_scale, &latency_s, &angle_noise_rad, &velocity_noise_rad_s}) {
    base::Require((*range)[0] <= (*range)[1], (*range)[0], "at most {}", (*range)[1]);
  }
}

PlantVariation RandomizeConfig::Draw(std::mt19937_64& rng) const {
  auto draw = [&rng](const std::array<double, 2>& range) {
    return std::uniform_real_distribution<double>(range[0], range[1])(rng);
  };
  PlantVariation v;
  v.payload_scale = draw(payload_scale);
  v.model_payload_scale = draw(model_payload_scale);
  for (double& scale : v.link_mass_scale) scale = draw(link_mass_scale);
  v.friction_scale = draw(friction_scale);
  v.torque_scale = draw(torque_scale);
  v.extra_latency_s = draw(latency_s);
  v.extra_angle_noise_rad = draw(angle_noise_rad);
  v.extra_velocity_noise_rad_s = draw(velocity_noise_rad_s);
  v.noise_seed = rng();
  return v;
}

VariedPlant PlantVariation::Apply(const LimbConfig& limb, const LoadConfig& load,
                                  const MotorConfig& motor, const SensorConfig& sensor) const {
  VariedPlant p{limb, load, load.Modelled(), motor};
  for (int i = 0; i < kNumJoints; ++i) p.limb.link_mass_kg[i] *= link_mass_scale[i];
  p.load.mass_kg *= payload_scale;
  p.model_load.mass_kg *= model_payload_scale;
  for (int i = 0; i < kNumJoints; ++i) {
    p.motor.coulomb_friction_nm[i] *= friction_scale;
    p.motor.viscous_friction_nm_s_per_rad[i] *= friction_scale;
  }
  p.motor.torque_scale *= torque_scale;
  p.motor.latency_s += extra_latency_s;
  p.angle_noise_rad = sensor.angle_noise_rad + extra_angle_noise_rad;
  p.velocity_noise_rad_s = sensor.velocity_noise_rad_s + extra_velocity_noise_rad_s;
  return p;
}

RandomizeConfig RandomizeConfig::Narrowed(double width) const {
  GAITLAB_DEMAND(width >= 0 && width <= 1);
  if (width >= 1) return *this;
  RandomizeConfig r = *this;
  const auto narrow = [width](std::array<double, 2>& range, double nominal) {
    const double n = std::clamp(nominal, range[0], range[1]);
    range = {n + width * (range[0] - n), n + width * (range[1] - n)};
  };
  for (auto* scale : {&r.payload_scale, &r.model_payload_scale, &r.link_mass_scale,
                      &r.friction_scale, &r.torque_scale}) {
    narrow(*scale, 1.0);
  }
  for (auto* addition : {&r.latency_s, &r.angle_noise_rad, &r.velocity_noise_rad_s}) {
    narrow(*addition, 0.0);
  }
  return r;
}

void CheckSimFitsLimb(const SimConfig& sim, const LimbConfig& limb) {
  base::Require(sim.link_radius_m < 0.5 * limb.link_length_m[kNumJoints - 1], sim.link_radius_m,
                "below half of {}", limb.link_length_m[kNumJoints - 1]);
}

}  // namespace sim2d
