#pragma once
// Test helper: a second motor protocol, not MIT, that proves the hw::MotorProtocol seam. CANopen
// flavoured and little-endian, with decimal fixed point instead of MIT's bit fields, its own ids,
// and a choice of feedback mode (a reply per command, or cyclic readings while enabled):
//
//   control   id 0x000,        2 bytes: [verb, node]; verb 0x01 enable, 0x02 disable, 0x03 zero
//   command   id 0x200 + node, 8 bytes: p int16 (mrad) | v int16 (mrad/s) | kp uint8 (N·m/rad)
//                                       | kd uint8 (0.05 N·m·s/rad) | τff int16 (mN·m)
//   reading   id 0x180 + node, 6 bytes: q int16 (mrad) | ω int16 (mrad/s) | τ int16 (mN·m),
//                              8 bytes: and temperature int8 (°C) | fault uint8
//
// Values are motor side (the mounting is the motor section's), nodes are the bus's CAN ids. The
// plant's wire (sim2d::WireModel) is the same fields' round trip.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hw/mit_protocol.h"
#include "hw/motor_bus.h"
#include "hw/motor_protocol.h"
#include "hw/odrive_protocol.h"
#include "sim2d/motor.h"

namespace hw::testing {

class TestProtocol final : public MotorProtocol {
 public:
  static constexpr uint32_t kControlId = 0x000;
  static constexpr uint32_t kCommandBase = 0x200;
  static constexpr uint32_t kReadingBase = 0x180;
  static constexpr uint8_t kEnable = 0x01, kDisable = 0x02, kZero = 0x03;
  static constexpr double kMilli = 1000.0;  // counts per rad, rad/s, N·m
  static constexpr double kKdPerCount = 0.05;
  static constexpr int kLowestTemperature_c = -40;

  TestProtocol(const MotorBusConfig& bus, const sim2d::MotorConfig& motor, FeedbackMode mode)
      : bus_(bus), motor_(motor), mode_(mode) {}

  const char* name() const override { return "test"; }
  FeedbackMode feedback_mode() const override { return mode_; }
  std::vector<CanFrame> EnableFrames(int joint) const override {
    return {MakeFrame(kControlId, {kEnable, Node(joint)})};
  }
  std::vector<CanFrame> DisableFrames(int joint) const override {
    return {MakeFrame(kControlId, {kDisable, Node(joint)})};
  }
  CanFrame CommandFrame(int joint, const sim2d::ImpedanceCommand& command,
                        bool* adjusted) const override {
    if (adjusted != nullptr) *adjusted = false;  // no reserved patterns
    CanFrame f = CommandPayload(motor_.mount(joint), command);
    f.id = kCommandBase + Node(joint);
    return f;
  }
  Feedback Decode(const CanFrame& frame) const override {
    Feedback feedback;
    const uint32_t id = frame.can_id();
    if (frame.remote() || frame.extended() || frame.fd || id < kReadingBase || id >= kCommandBase) {
      return feedback;
    }
    feedback.kind = Feedback::Kind::kRejected;
    const int j = JointOf(id - kReadingBase);
    if (j < 0 || (frame.len != 6 && frame.len != 8)) return feedback;
    feedback.kind = Feedback::Kind::kReading;
    feedback.joint = j;
    feedback.reading = ReadingOf(motor_.mount(j), frame);
    return feedback;
  }
  std::string FaultName(uint32_t code) const override {
    switch (code) {
      case 1:
        return "drive overheated";
      case 2:
        return "phase overcurrent";
      default:
        return "a fault this test protocol does not define";
    }
  }
  int lowest_temperature_c() const override { return kLowestTemperature_c; }

  MotorRequest DecodeRequest(const CanFrame& frame) const override {
    MotorRequest request;
    const uint32_t id = frame.can_id();
    if (frame.error() || frame.remote() || frame.extended() || frame.fd) return request;
    if (id == kControlId) {
      if (frame.len != 2) return request;
      request.joint = JointOf(frame.data[1]);
      if (request.joint < 0) return request;
      request.kind = frame.data[0] == kEnable    ? MotorRequest::Kind::kEnable
                     : frame.data[0] == kDisable ? MotorRequest::Kind::kDisable
                     : frame.data[0] == kZero    ? MotorRequest::Kind::kSetZero
                                                 : MotorRequest::Kind::kMalformed;
      return request;
    }
    if (id < kCommandBase) return request;
    request.joint = JointOf(id - kCommandBase);
    if (request.joint < 0) return request;
    if (frame.len != 8) {
      request.kind = MotorRequest::Kind::kMalformed;
      return request;
    }
    request.kind = MotorRequest::Kind::kCommand;
    request.command = CommandOf(motor_.mount(request.joint), frame);
    return request;
  }
  std::vector<CanFrame> EncodeReading(int joint, const MotorReading& reading) const override {
    CanFrame f = ReadingPayload(motor_.mount(joint), reading);
    f.id = kReadingBase + Node(joint);
    return {f};
  }
  void Garble(CanFrame* frame, std::mt19937_64& rng) const override {
    switch (static_cast<int>(rng() % 3)) {
      case 0: {  // one flipped bit in the angle, speed or torque
        const int bit = static_cast<int>(rng() % 48);
        frame->data[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
        break;
      }
      case 1:  // cut short
        frame->len = static_cast<uint8_t>(rng() % 6);
        std::fill(frame->data.begin() + frame->len, frame->data.end(), 0);
        break;
      default:  // another node's reading (16 nodes on)
        frame->id += 0x10;
        break;
    }
  }

  sim2d::ImpedanceCommand CommandOverTheWire(
      const sim2d::MotorConfig& motor, int joint,
      const sim2d::ImpedanceCommand& command) const override {
    const sim2d::JointMount mount = motor.mount(joint);
    return CommandOf(mount, CommandPayload(mount, command));
  }
  sim2d::JointReading ReadingOverTheWire(const sim2d::MotorConfig& motor, int joint,
                                         const sim2d::JointReading& truth) const override {
    const sim2d::JointMount mount = motor.mount(joint);
    MotorReading reading;
    reading.q_rad = truth.q_rad;
    reading.omega_rad_s = truth.omega_rad_s;
    reading.tau_nm = truth.tau_nm;
    const MotorReading back = ReadingOf(mount, ReadingPayload(mount, reading));
    return {back.q_rad, back.omega_rad_s, back.tau_nm};
  }

 private:
  uint8_t Node(int joint) const { return static_cast<uint8_t>(bus_.can_id[joint]); }
  int JointOf(uint32_t node) const {
    for (int j = 0; j < sim2d::kNumJoints; ++j) {
      if (static_cast<uint32_t>(bus_.can_id[j]) == node) return j;
    }
    return -1;
  }
  // A command's and a reading's fields (the frame without its id), and back, joint side.
  static CanFrame CommandPayload(const sim2d::JointMount& mount,
                                 const sim2d::ImpedanceCommand& command) {
    const MitCommand m = MotorCommandFromJoint(mount, command);
    CanFrame f;
    f.len = 8;
    PutInt16(f, 0, m.p_rad * kMilli);
    PutInt16(f, 2, m.v_rad_s * kMilli);
    f.data[4] = static_cast<uint8_t>(std::clamp(std::lround(m.kp), 0L, 255L));
    f.data[5] = static_cast<uint8_t>(std::clamp(std::lround(m.kd / kKdPerCount), 0L, 255L));
    PutInt16(f, 6, m.tau_ff_nm * kMilli);
    return f;
  }
  static sim2d::ImpedanceCommand CommandOf(const sim2d::JointMount& mount, const CanFrame& f) {
    MitCommand m;
    m.p_rad = GetInt16(f, 0) / kMilli;
    m.v_rad_s = GetInt16(f, 2) / kMilli;
    m.kp = f.data[4];
    m.kd = f.data[5] * kKdPerCount;
    m.tau_ff_nm = GetInt16(f, 6) / kMilli;
    return JointCommandFromMotor(mount, m);
  }
  static CanFrame ReadingPayload(const sim2d::JointMount& mount, const MotorReading& reading) {
    CanFrame f;
    f.len = 6;
    PutInt16(f, 0, sim2d::MotorPositionFromJoint(mount, reading.q_rad) * kMilli);
    PutInt16(f, 2, mount.direction * mount.gear_ratio * reading.omega_rad_s * kMilli);
    PutInt16(f, 4, mount.direction * reading.tau_nm / mount.gear_ratio * kMilli);
    if (reading.temperature_c || reading.fault_code) {
      f.len = 8;
      f.data[6] = static_cast<uint8_t>(
          static_cast<int8_t>(std::clamp(reading.temperature_c.value_or(0), -128, 127)));
      f.data[7] = static_cast<uint8_t>(reading.fault_code.value_or(0));
    }
    return f;
  }
  static MotorReading ReadingOf(const sim2d::JointMount& mount, const CanFrame& f) {
    MotorReading r;
    r.q_rad = sim2d::JointAngleFromMotor(mount, GetInt16(f, 0) / kMilli);
    r.omega_rad_s = mount.direction * GetInt16(f, 2) / kMilli / mount.gear_ratio;
    r.tau_nm = mount.direction * mount.gear_ratio * GetInt16(f, 4) / kMilli;
    if (f.len == 8) {
      r.temperature_c = static_cast<int8_t>(f.data[6]);
      r.fault_code = f.data[7];
    }
    return r;
  }
  static void PutInt16(CanFrame& f, int at, double counts) {
    const auto v = static_cast<int16_t>(std::clamp(std::lround(counts), -32767L, 32767L));
    f.data[at] = static_cast<uint8_t>(static_cast<uint16_t>(v) & 0xFF);
    f.data[at + 1] = static_cast<uint8_t>(static_cast<uint16_t>(v) >> 8);
  }
  static double GetInt16(const CanFrame& f, int at) {
    return static_cast<int16_t>(static_cast<uint16_t>(f.data[at] | (f.data[at + 1] << 8)));
  }

  MotorBusConfig bus_;
  sim2d::MotorConfig motor_;
  FeedbackMode mode_;
};

/// The protocols the limb's safety tests run against.
enum class ProtocolKind { kMit, kTestReplies, kTestCyclic, kOdrive };

inline const char* ToString(ProtocolKind kind) {
  switch (kind) {
    case ProtocolKind::kMit:
      return "Mit";
    case ProtocolKind::kTestReplies:
      return "TestReplies";
    case ProtocolKind::kTestCyclic:
      return "TestCyclic";
    case ProtocolKind::kOdrive:
      return "Odrive";
  }
  return "?";
}

/// The motors each protocol's rigs emulate: the default section, or for ODrive the drive's cascade
/// at the MIT law's stiffness (vel_gain = kd, pos_gain = kp/kd, no drive integrator, as
/// experiments/motors/quickstart_odrive.yaml: the firmware's defaults hold no limb of this size).
inline sim2d::MotorConfig MotorFor(ProtocolKind kind) {
  sim2d::MotorConfig motor;
  if (kind != ProtocolKind::kOdrive) return motor;
  motor.model = "odrive_cascade";
  motor.odrive_pos_gain_rad_s_per_rad = {2.0, 4.0, 15.0};
  motor.odrive_vel_gain_nm_s_per_rad = {5.0, 5.0, 4.0};
  motor.odrive_vel_integrator_gain_nm_per_rad = {0.0, 0.0, 0.0};
  return motor;
}

inline std::unique_ptr<const MotorProtocol> MakeProtocol(ProtocolKind kind,
                                                         const MotorBusConfig& bus,
                                                         const sim2d::MotorConfig& motor) {
  switch (kind) {
    case ProtocolKind::kMit:
      return std::make_unique<MitProtocol>(bus, motor);
    case ProtocolKind::kTestReplies:
      return std::make_unique<TestProtocol>(bus, motor, FeedbackMode::kReplyPerCommand);
    case ProtocolKind::kTestCyclic:
      return std::make_unique<TestProtocol>(bus, motor, FeedbackMode::kCyclic);
    case ProtocolKind::kOdrive:
      return std::make_unique<OdriveProtocol>(bus, motor);
  }
  return nullptr;
}
/// `kind` on the default bus, over MotorFor(kind).
inline std::unique_ptr<const MotorProtocol> MakeProtocol(ProtocolKind kind) {
  return MakeProtocol(kind, MotorBusConfig{}, MotorFor(kind));
}

}  // namespace hw::testing
