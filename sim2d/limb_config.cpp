#include "sim2d/limb_config.h"

#include <sstream>
#include <stdexcept>

namespace sim2d {
namespace {

void Require(bool ok, const std::string& field, double value, const std::string& allowed) {
  if (ok) return;
  std::ostringstream msg;
  msg << field << " = " << value << " is out of range: expected " << allowed;
  throw std::invalid_argument(msg.str());
}

}  // namespace

void LimbConfig::Validate() const {
  for (int i = 0; i < 3; ++i) {
    const std::string n = std::to_string(i);
    Require(link_length_m[i] > 0 && link_length_m[i] <= 2, "limb.link_length_m[" + n + "]",
            link_length_m[i], "(0, 2] m");
    Require(link_mass_kg[i] > 0 && link_mass_kg[i] <= 50, "limb.link_mass_kg[" + n + "]",
            link_mass_kg[i], "(0, 50] kg");
    Require(joint_lower_deg[i] >= -180 && joint_lower_deg[i] <= 180,
            "limb.joint_lower_deg[" + n + "]", joint_lower_deg[i], "[-180, 180] deg");
    Require(joint_upper_deg[i] >= -180 && joint_upper_deg[i] <= 180,
            "limb.joint_upper_deg[" + n + "]", joint_upper_deg[i], "[-180, 180] deg");
    Require(joint_lower_deg[i] < joint_upper_deg[i], "limb.joint_lower_deg[" + n + "]",
            joint_lower_deg[i], "below limb.joint_upper_deg[" + n + "]");
  }
  Require(hip_height_m > 0 && hip_height_m <= 5, "limb.hip_height_m", hip_height_m, "(0, 5] m");
  Require(torque_limit_nm > 0 && torque_limit_nm <= 1000, "limb.torque_limit_nm", torque_limit_nm,
          "(0, 1000] N·m");
  Require(velocity_limit_rad_s > 0 && velocity_limit_rad_s <= 100, "limb.velocity_limit_rad_s",
          velocity_limit_rad_s, "(0, 100] rad/s");
}

void LoadConfig::Validate() const {
  Require(mass_kg >= 0 && mass_kg <= 50, "load.mass_kg", mass_kg, "[0, 50] kg");
  if (mode != "fused" && mode != "force") {
    throw std::invalid_argument("load.mode = '" + mode + "' is not allowed: expected fused | force");
  }
}

void TerrainConfig::Validate() const {
  Require(gravity_m_s2 >= 0 && gravity_m_s2 <= 50, "terrain.gravity_m_s2", gravity_m_s2,
          "[0, 50] m/s²");
  Require(ramp_base_m > 0 && ramp_base_m <= 1, "terrain.ramp_base_m", ramp_base_m, "(0, 1] m");
  Require(ramp_height_m > 0 && ramp_height_m <= 0.5, "terrain.ramp_height_m", ramp_height_m,
          "(0, 0.5] m");
  Require(ramp_run_m > 0 && ramp_run_m <= ramp_base_m / 2, "terrain.ramp_run_m", ramp_run_m,
          "(0, ramp_base_m / 2] m");
}

}  // namespace sim2d
