#pragma once
/// The limb's physical description (DESIGN §2). Every field is a key of the experiment file's `limb`,
/// `load` and `terrain` sections; the defaults are the paper rig's.

#include <array>
#include <string>

namespace sim2d {

/// Geometry, masses and joint ranges of the three-link limb (hip → foot).
struct LimbConfig {
  /// Link lengths hip→knee, knee→ankle, ankle→endpoint, m. Range (0, 2].
  std::array<double, 3> link_length_m{0.20, 0.20, 0.08};
  /// Link masses (uniform rods, motor housings included), kg. Range (0, 50].
  std::array<double, 3> link_mass_kg{0.6, 0.4, 0.2};
  /// Height of the hip joint J1 above the ground line, m. Range (0, 5].
  double hip_height_m = 0.40;
  /// Lower joint limits q1, q2, q3, degrees. Each in [-180, 180] and below its upper limit.
  std::array<double, 3> joint_lower_deg{-90.0, -165.0, -120.0};
  /// Upper joint limits q1, q2, q3, degrees. Each in [-180, 180].
  std::array<double, 3> joint_upper_deg{120.0, 5.0, 120.0};
  /// Peak motor torque, N·m. Range (0, 1000].
  double torque_limit_nm = 40.0;
  /// Largest joint speed a command may ask for, rad/s. Range (0, 100].
  double velocity_limit_rad_s = 5.0;

  /// @throws std::invalid_argument naming the field and its allowed range.
  void Validate() const;
};

/// The external load carried at the endpoint.
struct LoadConfig {
  /// Payload mass at the endpoint, kg. Range [0, 50].
  double mass_kg = 0.0;
  /// `fused`: the payload's mass and inertia are fused into link 3 (a point mass at the endpoint);
  /// `force`: only its weight m·g acts at the endpoint, no inertia.
  std::string mode = "fused";

  void Validate() const;
};

/// The ground and the ramp obstacle.
struct TerrainConfig {
  /// Gravity, m/s², acting along −y. Range [0, 50].
  double gravity_m_s2 = 9.81;
  /// Ramp base length along x, m. Range (0, 1].
  double ramp_base_m = 0.10;
  /// Ramp height, m. Range (0, 0.5].
  double ramp_height_m = 0.03;
  /// Horizontal run of each of the ramp's two slopes, m. Range (0, ramp_base_m / 2].
  double ramp_run_m = 0.03;

  void Validate() const;
};

}  // namespace sim2d
