#include "hw/mit_protocol.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "base/demand.h"

namespace hw {
namespace {

// A special frame: seven 0xFF bytes, then the marker byte.
constexpr uint8_t kSpecialFill = 0xFF;
constexpr uint8_t kEnterMarker = 0xFC;
constexpr uint8_t kExitMarker = 0xFD;
constexpr uint8_t kZeroMarker = 0xFE;
// A reply's temperature byte is a signed °C value.
constexpr int kTemperatureMin = -128;
constexpr int kTemperatureMax = 127;
uint8_t Hi(uint32_t v, int shift) {
  return static_cast<uint8_t>((v >> shift) & 0xFF);
}

}  // namespace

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

std::array<uint8_t, kMitCommandLen> PackCommand(const sim2d::MitCommand& command,
                                                const sim2d::MotorRanges& m, bool* nudged) {
  const uint32_t p =
      sim2d::FloatToUint(command.p_rad, m.p_min_rad, m.p_max_rad, sim2d::kMitPositionBits);
  const uint32_t v =
      sim2d::FloatToUint(command.v_rad_s, m.v_min_rad_s, m.v_max_rad_s, sim2d::kMitVelocityBits);
  const uint32_t kp = sim2d::FloatToUint(command.kp, m.kp_min, m.kp_max, sim2d::kMitGainBits);
  uint32_t kd = sim2d::FloatToUint(command.kd, m.kd_min, m.kd_max, sim2d::kMitGainBits);
  const uint32_t t =
      sim2d::FloatToUint(command.tau_ff_nm, m.t_min_nm, m.t_max_nm, sim2d::kMitTorqueBits);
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
    GAITLAB_DEMAND(!ClassifySpecial(bytes).has_value());
  }
  if (nudged != nullptr) *nudged = collides;
  return bytes;
}

sim2d::MitCommand UnpackCommand(std::span<const uint8_t> d, const sim2d::MotorRanges& m) {
  GAITLAB_DEMAND(d.size() == static_cast<size_t>(kMitCommandLen));
  const uint32_t p = (uint32_t{d[0]} << 8) | d[1];
  const uint32_t v = (uint32_t{d[2]} << 4) | (d[3] >> 4);
  const uint32_t kp = ((uint32_t{d[3]} & 0xF) << 8) | d[4];
  const uint32_t kd = (uint32_t{d[5]} << 4) | (d[6] >> 4);
  const uint32_t t = ((uint32_t{d[6]} & 0xF) << 8) | d[7];
  sim2d::MitCommand c;
  c.p_rad = sim2d::UintToFloat(p, m.p_min_rad, m.p_max_rad, sim2d::kMitPositionBits);
  c.v_rad_s = sim2d::UintToFloat(v, m.v_min_rad_s, m.v_max_rad_s, sim2d::kMitVelocityBits);
  c.kp = sim2d::UintToFloat(kp, m.kp_min, m.kp_max, sim2d::kMitGainBits);
  c.kd = sim2d::UintToFloat(kd, m.kd_min, m.kd_max, sim2d::kMitGainBits);
  c.tau_ff_nm = sim2d::UintToFloat(t, m.t_min_nm, m.t_max_nm, sim2d::kMitTorqueBits);
  return c;
}

int PackReply(const MitReply& r, const sim2d::MotorRanges& m, bool long_form,
              std::span<uint8_t, kMitLongReplyLen> out) {
  const uint32_t p = sim2d::FloatToUint(r.p_rad, m.p_min_rad, m.p_max_rad, sim2d::kMitPositionBits);
  const uint32_t v =
      sim2d::FloatToUint(r.v_rad_s, m.v_min_rad_s, m.v_max_rad_s, sim2d::kMitVelocityBits);
  const uint32_t t = sim2d::FloatToUint(r.tau_nm, m.t_min_nm, m.t_max_nm, sim2d::kMitTorqueBits);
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

std::optional<MitReply> UnpackReply(std::span<const uint8_t> d, const sim2d::MotorRanges& m) {
  if (d.size() < static_cast<size_t>(kMitReplyLen)) return std::nullopt;
  const uint32_t p = (uint32_t{d[1]} << 8) | d[2];
  const uint32_t v = (uint32_t{d[3]} << 4) | (d[4] >> 4);
  const uint32_t t = ((uint32_t{d[4]} & 0xF) << 8) | d[5];
  MitReply r;
  r.motor_id = d[0];
  r.p_rad = sim2d::UintToFloat(p, m.p_min_rad, m.p_max_rad, sim2d::kMitPositionBits);
  r.v_rad_s = sim2d::UintToFloat(v, m.v_min_rad_s, m.v_max_rad_s, sim2d::kMitVelocityBits);
  r.tau_nm = sim2d::UintToFloat(t, m.t_min_nm, m.t_max_nm, sim2d::kMitTorqueBits);
  if (d.size() >= static_cast<size_t>(kMitLongReplyLen)) {
    r.temperature_c = static_cast<int8_t>(d[6]);
    r.error_code = d[7];
  }
  return r;
}

}  // namespace hw
