#pragma once
/// The seam between the limb and its motors' wire format (docs/design.md §8): what a drive family's
/// frames mean, apart from the bus that carries them (hw/can_bus.h) and from the safety, schedule
/// and lifecycle of the limb that sends them (hw/can_limb.h). A protocol speaks for both ends: the
/// host (CanLimb) encodes commands and decodes readings; the motor side (the emulator, the live
/// feed) decodes requests and encodes readings. Every value crosses the interface joint side: the
/// protocol owns the mounting (sim2d::JointMount) and the wire's units and resolutions (the fixed
/// point of MIT's fields lives in hw/mit_protocol.h, nowhere in sim2d).
///
/// MitProtocol (hw/mit_protocol.h) is the MIT format of T-Motor AK and CubeMars actuators,
/// OdriveProtocol (hw/odrive_protocol.h) ODrive's CANSimple. A new drive family is a new
/// implementation in hw/ and one line in MakeMotorProtocol.

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "hw/can_frame.h"
#include "hw/motor_bus.h"
#include "sim2d/motor.h"
#include "sim2d/wire_model.h"

namespace hw {

/// How a drive reports its state.
enum class FeedbackMode {
  /// Every frame addressed to a motor is answered with its state (MIT): the host polls.
  kReplyPerCommand,
  /// The drive sends its state on its own schedule (ODrive CANSimple, CANopen TPDOs) while enabled.
  kCyclic,
};

/// One motor's state as a frame reports it, joint side, as quantised on the wire.
struct MotorReading {
  double q_rad = 0.0;
  double omega_rad_s = 0.0;
  double tau_nm = 0.0;
  std::optional<int> temperature_c;    ///< when the frame carries one, °C
  std::optional<uint32_t> fault_code;  ///< when the frame carries one; 0 = no fault
};

/// What a frame on the bus is to the host.
struct Feedback {
  enum class Kind {
    kIgnored,   ///< not a motor's feedback (another node's traffic, a command echo)
    kRejected,  ///< meant as feedback but unreadable: too short, an unknown motor
    kReading,   ///< one motor's state (its torque too when `with_torque`)
    kTorque,    ///< one motor's torque alone, reading.tau_nm (a drive that sends it apart)
    kStatus,    ///< one drive's status (a heartbeat): it is alive; reading.fault_code
  };
  Kind kind = Kind::kIgnored;
  int joint = -1;  ///< kReading, kTorque, kStatus: the joint, 0-based
  MotorReading reading;
  /// kReading: whether reading.tau_nm is on this frame (else a kTorque frame carries it).
  bool with_torque = true;
};

/// What a frame on the bus asks of a motor (the motor side's view).
struct MotorRequest {
  enum class Kind {
    kNone,       ///< addressed to no motor
    kMalformed,  ///< addressed to `joint` but not a request the protocol defines
    kEnable,     ///< enter the closed loop (MIT: motor mode)
    kDisable,    ///< leave it: the motor goes limp
    kSetZero,    ///< the current position becomes the encoder's zero
    kCommand,    ///< put the joint under `command`
    kSetting,    ///< a setting of the drive's own (modes, gains, limits, clear errors)
  };
  Kind kind = Kind::kNone;
  int joint = -1;                   ///< all but kNone: the joint, 0-based
  sim2d::ImpedanceCommand command;  ///< kCommand: as the motor decodes it, joint side
};

/// A drive family's wire. A protocol is also the simulation's model of that wire
/// (sim2d::WireModel): whoever builds a plant for training, evaluation or emulation injects the
/// protocol MakeMotorProtocol picks, so the plant quantises with the codec's own resolutions.
class MotorProtocol : public sim2d::WireModel {
 public:
  /// The protocol's name for logs, e.g. "MIT".
  virtual const char* name() const = 0;
  virtual FeedbackMode feedback_mode() const = 0;
  /// kCyclic: how often the drive sends each motor's reading, s; 0: every control period of the
  /// emulated motors (the simulation's sub-step).
  virtual double reading_period_s() const { return 0.0; }
  /// How often the drive sends its status (EncodeStatus, a heartbeat) on its own, s; 0: never (a
  /// drive whose readings are its only sign of life).
  virtual double status_period_s() const { return 0.0; }
  /// Whether a zero-velocity command holds the angle it carries (ODrive's position input), so that
  /// a hold must be computed from the measured angles; false when the hold is damping alone (MIT
  /// with kp = 0) and the emergency stop may send it pre-encoded at any angle.
  virtual bool hold_needs_angle() const { return false; }

  // The host's side.

  /// The frames that put `joint`'s motor in its closed loop, in order.
  virtual std::vector<CanFrame> EnableFrames(int joint) const = 0;
  /// The frames that take `joint`'s motor out of it (the motor goes limp), in order. With the
  /// zero-velocity commands, what the emergency stop sends pre-encoded.
  virtual std::vector<CanFrame> DisableFrames(int joint) const = 0;
  /// The frame of one joint-side impedance command to `joint`'s motor, every field clamped to the
  /// wire's range. `*adjusted` (when given) says whether the protocol had to move the command off a
  /// reserved bit pattern (MIT: a special frame's bytes).
  virtual CanFrame CommandFrame(int joint, const sim2d::ImpedanceCommand& command,
                                bool* adjusted = nullptr) const = 0;
  /// What `frame` (not an error frame) is to the host.
  virtual Feedback Decode(const CanFrame& frame) const = 0;
  /// The fault a reading's non-zero fault code means, e.g. "over-temperature".
  virtual std::string FaultName(uint32_t code) const = 0;
  /// The lowest temperature the drive's sensor reports, °C: a lower reading is a sensor fault.
  virtual int lowest_temperature_c() const = 0;

  // The motors' side (the emulator, the live feed).

  /// What `frame` asks of a motor.
  virtual MotorRequest DecodeRequest(const CanFrame& frame) const = 0;
  /// The frames that report `reading` of `joint`'s motor. The reading's temperature and fault code
  /// go on the wire when present and the protocol carries them there (MIT: the 8-byte reply).
  virtual std::vector<CanFrame> EncodeReading(int joint, const MotorReading& reading) const = 0;
  /// The status frames of `joint`'s drive (status_period_s > 0), from the reading's fault code and
  /// temperature, `closed_loop` whether the motor is enabled. None by default.
  virtual std::vector<CanFrame> EncodeStatus(int /*joint*/, const MotorReading& /*reading*/,
                                             bool /*closed_loop*/) const {
    return {};
  }
  /// The emulator's garble fault: corrupts a reading's or a status frame in one of the ways a noisy
  /// bus would and the host must catch, drawing from `rng`.
  virtual void Garble(CanFrame* frame, std::mt19937_64& rng) const = 0;
};

/// The protocol the motors on `bus` speak, over the motor section's mounting and ranges. The one
/// place that names each implementation.
std::unique_ptr<MotorProtocol> MakeMotorProtocol(const MotorBusConfig& bus,
                                                 const sim2d::MotorConfig& motor);

}  // namespace hw
