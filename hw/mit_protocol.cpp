#include "hw/mit_protocol.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace hw {
namespace {

// A special frame: seven 0xFF bytes, then the marker byte.
constexpr uint8_t kSpecialFill = 0xFF;
constexpr uint8_t kEnterMarker = 0xFC;
constexpr uint8_t kExitMarker = 0xFD;
constexpr uint8_t kZeroMarker = 0xFE;
constexpr int kMaxFieldBits = 16;
// A reply's temperature byte is a signed °C value.
constexpr int kTemperatureMin = -128;
constexpr int kTemperatureMax = 127;
uint8_t Hi(uint32_t v, int shift) {
  return static_cast<uint8_t>((v >> shift) & 0xFF);
}

}  // namespace

void MotorModel::Validate() const {
  base::Require(!name.empty(), name, "a name");
  auto below = [](const double& lo, const double& hi) {
    base::Require(static_cast<float>(lo) < static_cast<float>(hi), lo,
                  "below {} in single precision", hi);
  };
  below(p_min_rad, p_max_rad);
  below(v_min_rad_s, v_max_rad_s);
  below(kp_min, kp_max);
  below(kd_min, kd_max);
  below(t_min_nm, t_max_nm);
}

uint32_t FloatToUint(double x, double x_min, double x_max, int bits) {
  assert(static_cast<float>(x_min) < static_cast<float>(x_max) && bits >= 1 &&
         bits <= kMaxFieldBits);
  // Single precision throughout, in the firmware's order of operations, so that host and motor
  // agree on every boundary value. fmaxf/fminf send NaN to x_min.
  const float lo = static_cast<float>(x_min);
  const float hi = static_cast<float>(x_max);
  const float xf = std::fmin(std::fmax(static_cast<float>(x), lo), hi);
  const float span = hi - lo;
  const float max_int = static_cast<float>((1 << bits) - 1);
  const int x_int = static_cast<int>((xf - lo) * max_int / span);
  return static_cast<uint32_t>(std::clamp(x_int, 0, (1 << bits) - 1));
}

double UintToFloat(uint32_t x_int, double x_min, double x_max, int bits) {
  assert(static_cast<float>(x_min) < static_cast<float>(x_max) && bits >= 1 &&
         bits <= kMaxFieldBits);
  const float lo = static_cast<float>(x_min);
  const float span = static_cast<float>(x_max) - lo;
  const float max_int = static_cast<float>((1 << bits) - 1);
  return static_cast<double>(static_cast<float>(x_int) * span / max_int + lo);
}

const char* DescribeMotorError(uint8_t code) {
  static constexpr std::array<const char*, 7> kFaults{
      "no fault",
      "over-temperature",
      "over-current",
      "over-voltage",
      "under-voltage",
      "encoder fault",
      "phase current unbalance (the hardware may be damaged)"};
  return code < kFaults.size() ? kFaults[code] : "an error code the AK manual does not define";
}

const char* ToString(MitSpecial special) {
  static constexpr std::array<const char*, 3> kNames{"enter motor mode", "exit motor mode",
                                                     "set zero"};
  return kNames[static_cast<std::size_t>(special)];
}

std::array<uint8_t, kMitCommandLen> SpecialFrameBytes(MitSpecial special) {
  std::array<uint8_t, kMitCommandLen> bytes;
  bytes.fill(kSpecialFill);
  switch (special) {
    case MitSpecial::kEnterMotorMode:
      bytes[7] = kEnterMarker;
      break;
    case MitSpecial::kExitMotorMode:
      bytes[7] = kExitMarker;
      break;
    case MitSpecial::kSetZero:
      bytes[7] = kZeroMarker;
      break;
  }
  return bytes;
}

std::optional<MitSpecial> ClassifySpecial(std::span<const uint8_t> data) {
  if (data.size() != static_cast<size_t>(kMitCommandLen)) return std::nullopt;
  for (int i = 0; i < kMitCommandLen - 1; ++i) {
    if (data[i] != kSpecialFill) return std::nullopt;
  }
  switch (data[kMitCommandLen - 1]) {
    case kEnterMarker:
      return MitSpecial::kEnterMotorMode;
    case kExitMarker:
      return MitSpecial::kExitMotorMode;
    case kZeroMarker:
      return MitSpecial::kSetZero;
    default:
      return std::nullopt;
  }
}

std::array<uint8_t, kMitCommandLen> PackCommand(const MitCommand& command, const MotorModel& m,
                                                bool* nudged) {
  const uint32_t p = FloatToUint(command.p_rad, m.p_min_rad, m.p_max_rad, kMitPositionBits);
  const uint32_t v = FloatToUint(command.v_rad_s, m.v_min_rad_s, m.v_max_rad_s, kMitVelocityBits);
  const uint32_t kp = FloatToUint(command.kp, m.kp_min, m.kp_max, kMitGainBits);
  uint32_t kd = FloatToUint(command.kd, m.kd_min, m.kd_max, kMitGainBits);
  const uint32_t t = FloatToUint(command.tau_ff_nm, m.t_min_nm, m.t_max_nm, kMitTorqueBits);
  auto pack = [&] {
    return std::array<uint8_t, kMitCommandLen>{
        Hi(p, 8),
        Hi(p, 0),
        Hi(v, 4),
        static_cast<uint8_t>(((v & 0xF) << 4) | (kp >> 8)),
        Hi(kp, 0),
        Hi(kd, 4),
        static_cast<uint8_t>(((kd & 0xF) << 4) | (t >> 8)),
        Hi(t, 0),
    };
  };
  std::array<uint8_t, kMitCommandLen> bytes = pack();
  const bool collides = ClassifySpecial(bytes).has_value();
  if (collides) {
    // All fields are at full scale here, so kd - 1 is in range and breaks bytes 5-6 out of the
    // 0xFF run whichever marker the torque field formed.
    kd -= 1;
    bytes = pack();
    assert(!ClassifySpecial(bytes).has_value());
  }
  if (nudged != nullptr) *nudged = collides;
  return bytes;
}

MitCommand UnpackCommand(std::span<const uint8_t> d, const MotorModel& m) {
  assert(d.size() == static_cast<size_t>(kMitCommandLen));
  const uint32_t p = (uint32_t{d[0]} << 8) | d[1];
  const uint32_t v = (uint32_t{d[2]} << 4) | (d[3] >> 4);
  const uint32_t kp = ((uint32_t{d[3]} & 0xF) << 8) | d[4];
  const uint32_t kd = (uint32_t{d[5]} << 4) | (d[6] >> 4);
  const uint32_t t = ((uint32_t{d[6]} & 0xF) << 8) | d[7];
  MitCommand c;
  c.p_rad = UintToFloat(p, m.p_min_rad, m.p_max_rad, kMitPositionBits);
  c.v_rad_s = UintToFloat(v, m.v_min_rad_s, m.v_max_rad_s, kMitVelocityBits);
  c.kp = UintToFloat(kp, m.kp_min, m.kp_max, kMitGainBits);
  c.kd = UintToFloat(kd, m.kd_min, m.kd_max, kMitGainBits);
  c.tau_ff_nm = UintToFloat(t, m.t_min_nm, m.t_max_nm, kMitTorqueBits);
  return c;
}

int PackReply(const MitReply& r, const MotorModel& m, bool long_form,
              std::span<uint8_t, kMitLongReplyLen> out) {
  const uint32_t p = FloatToUint(r.p_rad, m.p_min_rad, m.p_max_rad, kMitPositionBits);
  const uint32_t v = FloatToUint(r.v_rad_s, m.v_min_rad_s, m.v_max_rad_s, kMitVelocityBits);
  const uint32_t t = FloatToUint(r.tau_nm, m.t_min_nm, m.t_max_nm, kMitTorqueBits);
  out[0] = r.motor_id;
  out[1] = Hi(p, 8);
  out[2] = Hi(p, 0);
  out[3] = Hi(v, 4);
  out[4] = static_cast<uint8_t>(((v & 0xF) << 4) | (t >> 8));
  out[5] = Hi(t, 0);
  if (!long_form) {
    out[6] = out[7] = 0;
    return kMitReplyLen;
  }
  const int temperature = std::clamp(r.temperature_c.value_or(0), kTemperatureMin, kTemperatureMax);
  out[6] = static_cast<uint8_t>(static_cast<int8_t>(temperature));
  out[7] = r.error_code.value_or(0);
  return kMitLongReplyLen;
}

std::optional<MitReply> UnpackReply(std::span<const uint8_t> d, const MotorModel& m) {
  if (d.size() < static_cast<size_t>(kMitReplyLen)) return std::nullopt;
  const uint32_t p = (uint32_t{d[1]} << 8) | d[2];
  const uint32_t v = (uint32_t{d[3]} << 4) | (d[4] >> 4);
  const uint32_t t = ((uint32_t{d[4]} & 0xF) << 8) | d[5];
  MitReply r;
  r.motor_id = d[0];
  r.p_rad = UintToFloat(p, m.p_min_rad, m.p_max_rad, kMitPositionBits);
  r.v_rad_s = UintToFloat(v, m.v_min_rad_s, m.v_max_rad_s, kMitVelocityBits);
  r.tau_nm = UintToFloat(t, m.t_min_nm, m.t_max_nm, kMitTorqueBits);
  if (d.size() >= static_cast<size_t>(kMitLongReplyLen)) {
    r.temperature_c = static_cast<int8_t>(d[6]);
    r.error_code = d[7];
  }
  return r;
}

}  // namespace hw
