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
/// Fixed point follows the reference firmware (bgkatz/motorcontrol math_ops.c) bit for bit, in
/// single precision: x_int = (int)((x − x_min)·(2^bits − 1)/(x_max − x_min)) after clamping x to
/// the range (truncation, not rounding), and x = x_int·span/(2^bits − 1) + x_min back.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "base/fields.h"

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
/// ends must agree). Defaults are the T-Motor AK80-9's (p ±12.5 rad, v ±50 rad/s, kp 0–500,
/// kd 0–5, τ ±18 N·m). The key bounds are generous: they catch typos (a range in degrees, a lost
/// minus sign), not other motors.
struct MotorModel {
  std::string name{"AK80-9"};
  double p_min_rad{-12.5};
  double p_max_rad{12.5};
  double v_min_rad_s{-50.0};
  double v_max_rad_s{50.0};
  double kp_min{0.0};
  double kp_max{500.0};
  double kd_min{0.0};
  double kd_max{5.0};
  /// Feed-forward torque in commands, measured torque in replies.
  double t_min_nm{-18.0};
  double t_max_nm{18.0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Text("name", name, "motor model (for logs)");
    v.Field("p_min_rad", p_min_rad, "rad", Range::Closed(-1000, 1000),
            "position range of the protocol, low end");
    v.Field("p_max_rad", p_max_rad, "rad", Range::Closed(-1000, 1000), "position range, high end");
    v.Field("v_min_rad_s", v_min_rad_s, "rad/s", Range::Closed(-1000, 1000),
            "velocity range, low end");
    v.Field("v_max_rad_s", v_max_rad_s, "rad/s", Range::Closed(-1000, 1000),
            "velocity range, high end");
    v.Field("kp_min", kp_min, "N·m/rad", Range::Closed(0, 1e4), "kp range, low end");
    v.Field("kp_max", kp_max, "N·m/rad", Range::Closed(0, 1e4), "kp range, high end");
    v.Field("kd_min", kd_min, "N·m·s/rad", Range::Closed(0, 1000), "kd range, low end");
    v.Field("kd_max", kd_max, "N·m·s/rad", Range::Closed(0, 1000), "kd range, high end");
    v.Field("t_min_nm", t_min_nm, "N·m", Range::Closed(-1000, 1000), "torque range, low end");
    v.Field("t_max_nm", t_max_nm, "N·m", Range::Closed(-1000, 1000), "torque range, high end");
  }
  /// A name, and each range's low end below its high end in single precision (the codec's and the
  /// firmware's arithmetic: ends equal as floats would divide by zero). @throws base::RuleBroken.
  void Validate() const;

  /// The T-Motor AK80-9.
  static MotorModel Ak80_9() { return MotorModel{}; }
};

/// Clamps x to [x_min, x_max], then truncates (x − x_min)·(2^bits − 1)/span to an integer, in
/// single precision as the firmware does. Asserts x_min < x_max and 1 ≤ bits ≤ 16.
uint32_t FloatToUint(double x, double x_min, double x_max, int bits);
/// The inverse map: x_int·span/(2^bits − 1) + x_min, in single precision.
double UintToFloat(uint32_t x_int, double x_min, double x_max, int bits);

/// One MIT command: the driver applies τ = kp·(p − θ) + kd·(v − ω) + τff, within its torque limit.
struct MitCommand {
  double p_rad{0.0};      ///< position reference, rad
  double v_rad_s{0.0};    ///< velocity reference, rad/s
  double kp{0.0};         ///< position gain, N·m/rad
  double kd{0.0};         ///< velocity gain, N·m·s/rad
  double tau_ff_nm{0.0};  ///< feed-forward torque, N·m
};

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
