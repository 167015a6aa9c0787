#pragma once
/// What a simulated motor needs to know of the drive's wire (docs/design.md §3): every command and
/// reply crosses it as the protocol's fixed-point fields, so a plant quantises them the same way.
/// The wire's resolutions are the protocol's, not the physics': a plant takes a WireModel by
/// injection (the motors' protocol, hw::MakeMotorProtocol, implements it) and skips it when
/// motor.quantize is off. NoWire() is the identity, for a plant without one.

#include <memory>

#include "sim2d/motor.h"

namespace sim2d {

/// A measured joint angle, speed and torque.
struct JointReading {
  double q_rad = 0.0;
  double omega_rad_s = 0.0;
  double tau_nm = 0.0;
};

/// The drive's wire as the simulation sees it. Both maps are joint side, over `motor`'s mounting
/// and fixed-point ranges (the experiment file's motor section); the resolutions are the wire's.
class WireModel {
 public:
  virtual ~WireModel() = default;

  /// `command` to `joint`'s motor as the motor decodes it, every field through its wire field.
  virtual ImpedanceCommand CommandOverTheWire(const MotorConfig& motor, int joint,
                                              const ImpedanceCommand& command) const = 0;
  /// `joint`'s true angle, speed and torque as the motor's reply reports them.
  virtual JointReading ReadingOverTheWire(const MotorConfig& motor, int joint,
                                          const JointReading& truth) const = 0;
};

/// No wire: commands and readings arrive as they were sent, bit for bit.
std::shared_ptr<const WireModel> NoWire();

/// The wire a plant with `motor` quantises through: `wire` when motor.quantize, else NoWire().
/// Demands a `wire`.
std::shared_ptr<const WireModel> PlantWire(const MotorConfig& motor,
                                           std::shared_ptr<const WireModel> wire);

}  // namespace sim2d
