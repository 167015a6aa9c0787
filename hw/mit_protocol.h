#pragma once
/// The MIT motor protocol (the mini-cheetah format that T-Motor AK and CubeMars actuators speak).
///
/// Command, 8 bytes, each field an unsigned fixed-point value over the model's range, MSB first:
///
///     byte 0-1: p[15-0] | byte 2: v[11-4] | byte 3: v[3-0] kp[11-8] | byte 4: kp[7-0]
///     byte 5: kd[11-4]  | byte 6: kd[3-0] t[11-8] | byte 7: t[7-0]
///
/// Reply, 6 bytes (8 with a T-Motor/CubeMars temperature and error byte):
///
///     byte 0: motor id | byte 1-2: p[15-0] | byte 3: v[11-4] | byte 4: v[3-0] t[11-8]
///     byte 5: t[7-0]   | byte 6: temperature, °C (signed) | byte 7: error code
///
/// The T-Motor AK driver's temperature byte is its board temperature as a signed °C value over
/// −20…127 °C, and its error byte one code of the AK Series Actuator Driver Manual (§5.2, the
/// servo-mode reply whose last two bytes the MIT reply shares): 0 no fault, 1 over-temperature,
/// 2 over-current, 3 over-voltage, 4 under-voltage, 5 encoder fault, 6 phase current unbalance.
///
/// Special 8-byte frames: FF FF FF FF FF FF FF FC enter motor mode, …FD exit motor mode, …FE set
/// the current position as zero. The motor answers every frame addressed to it with a reply.
///
/// Fixed point is FloatToUint/UintToFloat (the reference firmware's, bit for bit) over the motor's
/// ranges (sim2d::MotorRanges, the experiment file's motor section). The simulation quantises
/// through the same numbers: MitProtocol is the plant's sim2d::WireModel.
///
/// The codec functions below are the frames' bytes; MitProtocol puts them behind the
/// hw::MotorProtocol seam, with the bus's ids and the motors' mounting.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "hw/motor_bus.h"
#include "hw/motor_protocol.h"
#include "sim2d/motor.h"

namespace hw {

/// Bit widths of the MIT fields.
inline constexpr int kMitPositionBits = 16;
inline constexpr int kMitVelocityBits = 12;
inline constexpr int kMitGainBits = 12;
inline constexpr int kMitTorqueBits = 12;

/// Clamps x to [x_min, x_max], then truncates (x − x_min)·(2^bits − 1)/span to an integer, in
/// single precision as the firmware does (bgkatz/motorcontrol math_ops.c). Demands x_min < x_max
/// as floats and 1 ≤ bits ≤ 16.
uint32_t FloatToUint(double x, double x_min, double x_max, int bits);
/// The inverse map: x_int·span/(2^bits − 1) + x_min, in single precision.
double UintToFloat(uint32_t x_int, double x_min, double x_max, int bits);
/// x as it arrives through a field of `bits` over [x_min, x_max]: UintToFloat(FloatToUint(x)).
double OverTheWire(double x, double x_min, double x_max, int bits);

/// One MIT command, motor side: the values the frame's fields encode.
struct MitCommand {
  double p_rad = 0.0;      ///< position reference, rad
  double v_rad_s = 0.0;    ///< velocity reference, rad/s
  double kp = 0.0;         ///< position gain, N·m/rad
  double kd = 0.0;         ///< velocity gain, N·m·s/rad
  double tau_ff_nm = 0.0;  ///< feed-forward torque, N·m
};

/// A joint-side command in the motor's terms: speeds scale by direction·gear_ratio, gains by
/// 1/gear_ratio², torques by direction/gear_ratio.
MitCommand MotorCommandFromJoint(const sim2d::JointMount& joint, const sim2d::ImpedanceCommand& c);
/// A motor-side command in the joint's terms (the inverse map).
sim2d::ImpedanceCommand JointCommandFromMotor(const sim2d::JointMount& joint, const MitCommand& c);

/// Payload lengths: a command, a short reply and a long reply (with temperature and error).
inline constexpr int kMitCommandLen = 8;
inline constexpr int kMitReplyLen = 6;
inline constexpr int kMitLongReplyLen = 8;

/// One reply. Values are as quantised on the wire.
struct MitReply {
  uint8_t motor_id = 0;
  double p_rad{0.0};
  double v_rad_s{0.0};
  double tau_nm{0.0};
  std::optional<int> temperature_c;   ///< present in 8-byte replies
  std::optional<uint8_t> error_code;  ///< present in 8-byte replies; 0 = no fault
};

/// The lowest temperature the AK driver's sensor reports, °C: a lower reading is a sensor fault.
inline constexpr int kMinMotorTemperature_c = -20;

/// The fault an AK driver's error code means, e.g. "over-temperature"; "no fault" for 0 and
/// "an error code the AK manual does not define" past 6.
const char* DescribeMotorError(uint8_t code);

/// The special frames.
enum class MitSpecial { kEnterMotorMode, kExitMotorMode, kSetZero };

const char* ToString(MitSpecial special);

/// The 8 bytes of a special frame.
std::array<uint8_t, kMitCommandLen> SpecialFrameBytes(MitSpecial special);
/// Which special frame `data` is, if it is one (8 bytes FF … FC/FD/FE).
std::optional<MitSpecial> ClassifySpecial(std::span<const uint8_t> data);

/// Packs a command, clamping every field to the motor's range. A command whose bytes would equal a
/// special frame (every field at its maximum, the torque field at 0xFFC–0xFFE) is never produced:
/// the kd field is lowered by one LSB instead (the least disturbing change, 0.0012 N·m·s/rad for an
/// AK80-9, and towards less effort), and `*nudged` is set when given.
std::array<uint8_t, kMitCommandLen> PackCommand(const MitCommand& command,
                                                const sim2d::MotorRanges& ranges,
                                                bool* nudged = nullptr);
/// Unpacks a command (what a motor does with it). Asserts data.size() == 8.
MitCommand UnpackCommand(std::span<const uint8_t> data, const sim2d::MotorRanges& ranges);

/// Packs a reply, clamping to the motor's ranges. `long_form` adds the temperature (clamped to a
/// signed byte) and error bytes; the payload length is then 8, else 6. Returns the length.
int PackReply(const MitReply& reply, const sim2d::MotorRanges& ranges, bool long_form,
              std::span<uint8_t, kMitLongReplyLen> out);
/// Unpacks a reply of 6 or more bytes (temperature and error when 8). Returns nullopt for a
/// shorter payload.
std::optional<MitReply> UnpackReply(std::span<const uint8_t> data,
                                    const sim2d::MotorRanges& ranges);

/// The MIT protocol behind the seam: commands to each motor's CAN id, replies to the master id
/// carrying the motor's id in byte 0, a reply to every frame (kReplyPerCommand).
class MitProtocol final : public MotorProtocol {
 public:
  MitProtocol(const MotorBusConfig& bus, const sim2d::MotorConfig& motor);

  const char* name() const override { return "MIT"; }
  FeedbackMode feedback_mode() const override { return FeedbackMode::kReplyPerCommand; }
  /// "Enter motor mode".
  std::vector<CanFrame> EnableFrames(int joint) const override;
  /// "Exit motor mode".
  std::vector<CanFrame> DisableFrames(int joint) const override;
  /// PackCommand of the command in the motor's terms; `*adjusted` is PackCommand's `nudged`.
  CanFrame CommandFrame(int joint, const sim2d::ImpedanceCommand& command,
                        bool* adjusted = nullptr) const override;
  /// A standard data frame to the master id is a reply: shorter than 6 bytes or naming no motor
  /// of the bus it is rejected; anything else is ignored.
  Feedback Decode(const CanFrame& frame) const override;
  /// DescribeMotorError.
  std::string FaultName(uint32_t code) const override;
  int lowest_temperature_c() const override { return kMinMotorTemperature_c; }
  MotorRequest DecodeRequest(const CanFrame& frame) const override;
  /// The 8-byte reply when the reading has a temperature or a fault code, else the 6-byte one.
  std::vector<CanFrame> EncodeReading(int joint, const MotorReading& reading) const override;
  /// One of: a flipped bit in the position, speed or torque bytes; a cut length; a wrong motor id.
  void Garble(CanFrame* frame, std::mt19937_64& rng) const override;

  // The plant's wire (sim2d::WireModel), the same numbers as PackCommand/UnpackReply's.

  /// Every field of the command through its fixed-point field over `motor`'s ranges, in the
  /// motor's terms (PackCommand's fields without the special-frame nudge).
  sim2d::ImpedanceCommand CommandOverTheWire(const sim2d::MotorConfig& motor, int joint,
                                             const sim2d::ImpedanceCommand& command) const override;
  /// The angle, speed and torque through the reply's fields over `motor`'s ranges.
  sim2d::JointReading ReadingOverTheWire(const sim2d::MotorConfig& motor, int joint,
                                         const sim2d::JointReading& truth) const override;

 private:
  CanFrame FrameTo(int joint, std::span<const uint8_t, kMitCommandLen> bytes) const;
  // The joint whose motor has CAN id `id`, or −1.
  int JointOf(uint32_t id) const;

  MotorBusConfig bus_;
  sim2d::MotorConfig motor_;
};

}  // namespace hw
