#include "hw/mit_protocol.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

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
// A garbled reply gets one of: a flipped payload bit, a cut length, a wrong motor id.
constexpr int kGarbleModes = 3;
constexpr uint8_t kWrongIdBit = 0x80;  // motor ids are < 128 in practice, so this names no motor
constexpr int kBitsPerByte = 8;

uint8_t Hi(uint32_t v, int shift) {
  return static_cast<uint8_t>((v >> shift) & 0xFF);
}

constexpr int kMaxFieldBits = 16;

}  // namespace

uint32_t FloatToUint(double x, double x_min, double x_max, int bits) {
  GAITLAB_DEMAND(static_cast<float>(x_min) < static_cast<float>(x_max) && bits >= 1 &&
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
  GAITLAB_DEMAND(static_cast<float>(x_min) < static_cast<float>(x_max) && bits >= 1 &&
                 bits <= kMaxFieldBits);
  const float lo = static_cast<float>(x_min);
  const float span = static_cast<float>(x_max) - lo;
  const float max_int = static_cast<float>((1 << bits) - 1);
  return static_cast<double>(static_cast<float>(x_int) * span / max_int + lo);
}

double OverTheWire(double x, double x_min, double x_max, int bits) {
  return UintToFloat(FloatToUint(x, x_min, x_max, bits), x_min, x_max, bits);
}

MitCommand MotorCommandFromJoint(const sim2d::JointMount& j, const sim2d::ImpedanceCommand& c) {
  const double g2 = j.gear_ratio * j.gear_ratio;
  MitCommand m;
  m.p_rad = sim2d::MotorPositionFromJoint(j, c.p_ref_rad);
  m.v_rad_s = j.direction * j.gear_ratio * c.omega_ref_rad_s;
  m.kp = c.kp_nm_per_rad / g2;
  m.kd = c.kd_nm_s_per_rad / g2;
  m.tau_ff_nm = j.direction * c.tau_ff_nm / j.gear_ratio;
  return m;
}

sim2d::ImpedanceCommand JointCommandFromMotor(const sim2d::JointMount& j, const MitCommand& m) {
  const double g2 = j.gear_ratio * j.gear_ratio;
  sim2d::ImpedanceCommand c;
  c.p_ref_rad = sim2d::JointAngleFromMotor(j, m.p_rad);
  c.omega_ref_rad_s = j.direction * m.v_rad_s / j.gear_ratio;
  c.kp_nm_per_rad = m.kp * g2;
  c.kd_nm_s_per_rad = m.kd * g2;
  c.tau_ff_nm = j.direction * j.gear_ratio * m.tau_ff_nm;
  return c;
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

std::array<uint8_t, kMitCommandLen> PackCommand(const MitCommand& command,
                                                const sim2d::MotorRanges& m, bool* nudged) {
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
    GAITLAB_DEMAND(!ClassifySpecial(bytes).has_value());
  }
  if (nudged != nullptr) *nudged = collides;
  return bytes;
}

MitCommand UnpackCommand(std::span<const uint8_t> d, const sim2d::MotorRanges& m) {
  GAITLAB_DEMAND(d.size() == static_cast<size_t>(kMitCommandLen));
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

int PackReply(const MitReply& r, const sim2d::MotorRanges& m, bool long_form,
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

std::optional<MitReply> UnpackReply(std::span<const uint8_t> d, const sim2d::MotorRanges& m) {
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

MitProtocol::MitProtocol(const MotorBusConfig& bus, const sim2d::MotorConfig& motor)
    : bus_(bus), motor_(motor) {}

CanFrame MitProtocol::FrameTo(int joint, std::span<const uint8_t, kMitCommandLen> bytes) const {
  CanFrame frame;
  frame.id = static_cast<uint32_t>(bus_.can_id[joint]);
  frame.len = kMitCommandLen;
  std::copy(bytes.begin(), bytes.end(), frame.data.begin());
  return frame;
}

int MitProtocol::JointOf(uint32_t id) const {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (static_cast<uint32_t>(bus_.can_id[j]) == id) return j;
  }
  return -1;
}

std::vector<CanFrame> MitProtocol::EnableFrames(int joint) const {
  return {FrameTo(joint, SpecialFrameBytes(MitSpecial::kEnterMotorMode))};
}

std::vector<CanFrame> MitProtocol::DisableFrames(int joint) const {
  return {FrameTo(joint, SpecialFrameBytes(MitSpecial::kExitMotorMode))};
}

CanFrame MitProtocol::CommandFrame(int joint, const sim2d::ImpedanceCommand& command,
                                   bool* adjusted) const {
  return FrameTo(joint, PackCommand(MotorCommandFromJoint(motor_.mount(joint), command),
                                    motor_.ranges, adjusted));
}

Feedback MitProtocol::Decode(const CanFrame& frame) const {
  Feedback feedback;
  if (frame.remote() || frame.extended() || frame.fd ||
      frame.can_id() != static_cast<uint32_t>(bus_.master_can_id)) {
    return feedback;
  }
  feedback.kind = Feedback::Kind::kRejected;
  const std::optional<MitReply> reply =
      UnpackReply(std::span(frame.data.data(), frame.len), motor_.ranges);
  if (!reply) return feedback;
  const int j = JointOf(reply->motor_id);
  if (j < 0) return feedback;
  const sim2d::JointMount mount = motor_.mount(j);
  feedback.kind = Feedback::Kind::kReading;
  feedback.joint = j;
  MotorReading& r = feedback.reading;
  r.q_rad = sim2d::JointAngleFromMotor(mount, reply->p_rad);
  r.omega_rad_s = mount.direction * reply->v_rad_s / mount.gear_ratio;
  r.tau_nm = mount.direction * mount.gear_ratio * reply->tau_nm;
  r.temperature_c = reply->temperature_c;
  if (reply->error_code) r.fault_code = *reply->error_code;
  return feedback;
}

std::string MitProtocol::FaultName(uint32_t code) const {
  return code <= std::numeric_limits<uint8_t>::max()
             ? DescribeMotorError(static_cast<uint8_t>(code))
             : "an error code the AK manual does not define";
}

MotorRequest MitProtocol::DecodeRequest(const CanFrame& frame) const {
  MotorRequest request;
  if (frame.error() || frame.remote() || frame.extended() || frame.fd) return request;
  request.joint = JointOf(frame.can_id());
  if (request.joint < 0) return request;
  if (frame.len != kMitCommandLen) {
    request.kind = MotorRequest::Kind::kMalformed;
    return request;
  }
  const std::span<const uint8_t> data(frame.data.data(), kMitCommandLen);
  if (const std::optional<MitSpecial> special = ClassifySpecial(data)) {
    switch (*special) {
      case MitSpecial::kEnterMotorMode:
        request.kind = MotorRequest::Kind::kEnable;
        break;
      case MitSpecial::kExitMotorMode:
        request.kind = MotorRequest::Kind::kDisable;
        break;
      case MitSpecial::kSetZero:
        request.kind = MotorRequest::Kind::kSetZero;
        break;
    }
    return request;
  }
  request.kind = MotorRequest::Kind::kCommand;
  request.command =
      JointCommandFromMotor(motor_.mount(request.joint), UnpackCommand(data, motor_.ranges));
  return request;
}

std::vector<CanFrame> MitProtocol::EncodeReading(int joint, const MotorReading& reading) const {
  const sim2d::JointMount mount = motor_.mount(joint);
  MitReply reply;
  reply.motor_id = static_cast<uint8_t>(bus_.can_id[joint]);
  reply.p_rad = sim2d::MotorPositionFromJoint(mount, reading.q_rad);
  reply.v_rad_s = mount.direction * mount.gear_ratio * reading.omega_rad_s;
  reply.tau_nm = mount.direction * reading.tau_nm / mount.gear_ratio;
  reply.temperature_c = reading.temperature_c;
  if (reading.fault_code) reply.error_code = static_cast<uint8_t>(*reading.fault_code);
  const bool long_form = reading.temperature_c.has_value() || reading.fault_code.has_value();
  CanFrame frame;
  frame.id = static_cast<uint32_t>(bus_.master_can_id);
  frame.len = static_cast<uint8_t>(
      PackReply(reply, motor_.ranges, long_form,
                std::span<uint8_t, kMitLongReplyLen>(frame.data.data(), kMitLongReplyLen)));
  return {frame};
}

void MitProtocol::Garble(CanFrame* frame, std::mt19937_64& rng) const {
  switch (static_cast<int>(rng() % kGarbleModes)) {
    case 0: {  // one flipped bit in the position, speed or torque bytes
      const int bit = static_cast<int>(rng() % ((kMitReplyLen - 1) * kBitsPerByte));
      frame->data[1 + bit / kBitsPerByte] ^= static_cast<uint8_t>(1u << (bit % kBitsPerByte));
      break;
    }
    case 1:  // cut short
      frame->len = static_cast<uint8_t>(rng() % kMitReplyLen);
      std::fill(frame->data.begin() + frame->len, frame->data.end(), 0);
      break;
    default:  // the wrong motor id
      frame->data[0] ^= kWrongIdBit;
      break;
  }
}

sim2d::ImpedanceCommand MitProtocol::CommandOverTheWire(
    const sim2d::MotorConfig& motor, int joint, const sim2d::ImpedanceCommand& command) const {
  const sim2d::JointMount mount = motor.mount(joint);
  const sim2d::MotorRanges& r = motor.ranges;
  MitCommand m = MotorCommandFromJoint(mount, command);
  m.p_rad = OverTheWire(m.p_rad, r.p_min_rad, r.p_max_rad, kMitPositionBits);
  m.v_rad_s = OverTheWire(m.v_rad_s, r.v_min_rad_s, r.v_max_rad_s, kMitVelocityBits);
  m.kp = OverTheWire(m.kp, r.kp_min, r.kp_max, kMitGainBits);
  m.kd = OverTheWire(m.kd, r.kd_min, r.kd_max, kMitGainBits);
  m.tau_ff_nm = OverTheWire(m.tau_ff_nm, r.t_min_nm, r.t_max_nm, kMitTorqueBits);
  return JointCommandFromMotor(mount, m);
}

sim2d::JointReading MitProtocol::ReadingOverTheWire(const sim2d::MotorConfig& motor, int joint,
                                                    const sim2d::JointReading& truth) const {
  const sim2d::JointMount mount = motor.mount(joint);
  const sim2d::MotorRanges& r = motor.ranges;
  const double p = OverTheWire(sim2d::MotorPositionFromJoint(mount, truth.q_rad), r.p_min_rad,
                               r.p_max_rad, kMitPositionBits);
  const double v = OverTheWire(mount.direction * mount.gear_ratio * truth.omega_rad_s,
                               r.v_min_rad_s, r.v_max_rad_s, kMitVelocityBits);
  const double t = OverTheWire(mount.direction * truth.tau_nm / mount.gear_ratio, r.t_min_nm,
                               r.t_max_nm, kMitTorqueBits);
  return {sim2d::JointAngleFromMotor(mount, p), mount.direction * v / mount.gear_ratio,
          mount.direction * mount.gear_ratio * t};
}

}  // namespace hw
