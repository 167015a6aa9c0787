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
/// Special 8-byte frames: FF FF FF FF FF FF FF FC enter motor mode, …FD exit motor mode, …FE set
/// the current position as zero. The motor answers every frame addressed to it with a reply.
///
/// Fixed point follows the reference firmware (bgkatz/motorcontrol math_ops.c) bit for bit, in
/// single precision: x_int = (int)((x − x_min)·(2^bits − 1)/(x_max − x_min)) after clamping x to
/// the range (truncation, not rounding), and x = x_int·span/(2^bits − 1) + x_min back.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace hw {

/// Bit widths of the MIT fields.
inline constexpr int kMitPositionBits = 16;
inline constexpr int kMitVelocityBits = 12;
inline constexpr int kMitGainBits = 12;
inline constexpr int kMitTorqueBits = 12;
/// Payload lengths: a command, a short reply and a long reply (with temperature and error).
inline constexpr int kMitCommandLen = 8;
inline constexpr int kMitReplyLen = 6;
inline constexpr int kMitLongReplyLen = 8;

/// The fixed-point ranges of one motor model and firmware (the ranges are not on the wire: both
/// ends must agree). Defaults are the T-Motor AK80-9's.
struct MotorModel {
  /// A name for messages and experiment files.
  std::string name = "AK80-9";
  /// Position range, rad (output shaft). p_min < p_max, each in [-1000, 1000].
  double p_min_rad = -12.5;
  double p_max_rad = 12.5;
  /// Velocity range, rad/s. v_min < v_max, each in [-1000, 1000].
  double v_min_rad_s = -50.0;
  double v_max_rad_s = 50.0;
  /// Position gain range, N·m/rad. 0 ≤ kp_min < kp_max ≤ 10000.
  double kp_min = 0.0;
  double kp_max = 500.0;
  /// Velocity gain range, N·m·s/rad. 0 ≤ kd_min < kd_max ≤ 1000.
  double kd_min = 0.0;
  double kd_max = 5.0;
  /// Torque range, N·m (feed-forward torque in commands, measured torque in replies).
  /// t_min < t_max, each in [-1000, 1000].
  double t_min_nm = -18.0;
  double t_max_nm = 18.0;

  /// @throws std::invalid_argument naming `prefix.field` and its allowed range.
  void Validate(const std::string& prefix = "motor") const;

  /// The T-Motor AK80-9 (p ±12.5 rad, v ±50 rad/s, kp 0–500, kd 0–5, τ ±18 N·m).
  static MotorModel Ak80_9() { return MotorModel{}; }
};

/// Clamps x to [x_min, x_max], then truncates (x − x_min)·(2^bits − 1)/span to an integer, in
/// single precision as the firmware does. Asserts x_min < x_max and 1 ≤ bits ≤ 16.
uint32_t FloatToUint(double x, double x_min, double x_max, int bits);
/// The inverse map: x_int·span/(2^bits − 1) + x_min, in single precision.
double UintToFloat(uint32_t x_int, double x_min, double x_max, int bits);

/// One MIT command: the driver applies τ = kp·(p − θ) + kd·(v − ω) + τff, within its torque limit.
struct MitCommand {
  double p_rad = 0.0;      ///< position reference, rad
  double v_rad_s = 0.0;    ///< velocity reference, rad/s
  double kp = 0.0;         ///< position gain, N·m/rad
  double kd = 0.0;         ///< velocity gain, N·m·s/rad
  double tau_ff_nm = 0.0;  ///< feed-forward torque, N·m
};

/// One reply. Values are as quantised on the wire.
struct MitReply {
  uint8_t motor_id = 0;
  double p_rad = 0.0;
  double v_rad_s = 0.0;
  double tau_nm = 0.0;
  std::optional<int> temperature_c;   ///< present in 8-byte replies
  std::optional<uint8_t> error_code;  ///< present in 8-byte replies; 0 = no fault
};

/// The special frames.
enum class MitSpecial { kEnterMotorMode, kExitMotorMode, kSetZero };

const char* ToString(MitSpecial special);

/// The 8 bytes of a special frame.
std::array<uint8_t, kMitCommandLen> SpecialFrameBytes(MitSpecial special);
/// Which special frame `data` is, if it is one (8 bytes FF … FC/FD/FE).
std::optional<MitSpecial> ClassifySpecial(std::span<const uint8_t> data);

/// Packs a command, clamping every field to the model's range. A command whose bytes would equal a
/// special frame (every field at its maximum, the torque field at 0xFFC–0xFFE) is never produced:
/// the kd field is lowered by one LSB instead (the least disturbing change, 0.0012 N·m·s/rad for an
/// AK80-9, and towards less effort), and `*nudged` is set when given.
std::array<uint8_t, kMitCommandLen> PackCommand(const MitCommand& command, const MotorModel& model,
                                                bool* nudged = nullptr);
/// Unpacks a command (what a motor does with it). Asserts data.size() == 8.
MitCommand UnpackCommand(std::span<const uint8_t> data, const MotorModel& model);

/// Packs a reply, clamping to the model's ranges. `long_form` adds the temperature (clamped to a
/// signed byte) and error bytes; the payload length is then 8, else 6. Returns the length.
int PackReply(const MitReply& reply, const MotorModel& model, bool long_form,
              std::span<uint8_t, kMitLongReplyLen> out);
/// Unpacks a reply of 6 or more bytes (temperature and error when 8). Returns nullopt for a
/// shorter payload.
std::optional<MitReply> UnpackReply(std::span<const uint8_t> data, const MotorModel& model);

}  // namespace hw
