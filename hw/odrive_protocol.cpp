#include "hw/odrive_protocol.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <type_traits>

#include "base/demand.h"

namespace hw {
namespace {

constexpr double kRadPerTurn = 2.0 * std::numbers::pi;
// Set_Input_Pos's int16 fields count thousandths (can_simple.cpp: factor 0.001f).
constexpr float kScaledFactor = 0.001f;
constexpr double kScaledFactorExact = 0.001;
constexpr uint32_t kCmdMask = (1u << kOdriveCmdBits) - 1;
// Heartbeat byte 7: the controller's error flag in bit 0, trajectory done in bit 7.
constexpr uint8_t kControllerErrorBit = 0x01;
constexpr uint8_t kTrajectoryDoneBit = 0x80;
// A garbled frame gets one of: a flipped bit in its payload, a cut length, a command id that
// CANSimple does not define.
constexpr int kGarbleModes = 3;
constexpr uint32_t kUndefinedCmd = 0x1F;
constexpr int kBitsPerByte = 8;

static_assert(std::endian::native == std::endian::little,
              "the codec copies little-endian fields as the host's own");

// The little-endian field of type T at byte `at` of `data`.
template <class T>
T Get(const CanFrame& frame, int at) {
  T value;
  std::memcpy(&value, frame.data.data() + at, sizeof(T));
  return value;
}
template <class T>
void Put(CanFrame& frame, int at, T value) {
  std::memcpy(frame.data.data() + at, &value, sizeof(T));
}

// A count of thousandths, rounded to the nearest (the firmware's own can_setSignal would truncate
// the single-precision quotient: 1.5 turn/s to 1499) and clamped to the int16 field.
int16_t Scaled(float value) {
  if (std::isnan(value)) return 0;
  constexpr double kLo = std::numeric_limits<int16_t>::min();
  constexpr double kHi = std::numeric_limits<int16_t>::max();
  return static_cast<int16_t>(
      std::lround(std::clamp(static_cast<double>(value) / kScaledFactorExact, kLo, kHi)));
}
float Unscaled(int16_t raw) {
  return static_cast<float>(raw) * kScaledFactor;
}

// Payload bytes each command's fields span.
int FieldBytes(OdriveCmd cmd) {
  switch (cmd) {
    case OdriveCmd::kEstop:
    case OdriveCmd::kClearErrors:
      return 0;
    case OdriveCmd::kGetEncoderError:
    case OdriveCmd::kSetAxisState:
    case OdriveCmd::kSetInputTorque:
    case OdriveCmd::kSetPosGain:
    case OdriveCmd::kGetControllerError:
      return 4;
    case OdriveCmd::kHeartbeat:
    case OdriveCmd::kGetMotorError:
    case OdriveCmd::kGetEncoderEstimates:
    case OdriveCmd::kSetControllerMode:
    case OdriveCmd::kSetInputPos:
    case OdriveCmd::kSetInputVel:
    case OdriveCmd::kSetLimits:
    case OdriveCmd::kGetIq:
    case OdriveCmd::kSetVelGains:
      return 8;
  }
  return 8;
}

std::optional<OdriveCmd> KnownCmd(uint32_t id) {
  switch (static_cast<OdriveCmd>(id)) {
    case OdriveCmd::kHeartbeat:
    case OdriveCmd::kEstop:
    case OdriveCmd::kGetMotorError:
    case OdriveCmd::kGetEncoderError:
    case OdriveCmd::kSetAxisState:
    case OdriveCmd::kGetEncoderEstimates:
    case OdriveCmd::kSetControllerMode:
    case OdriveCmd::kSetInputPos:
    case OdriveCmd::kSetInputVel:
    case OdriveCmd::kSetInputTorque:
    case OdriveCmd::kSetLimits:
    case OdriveCmd::kGetIq:
    case OdriveCmd::kClearErrors:
    case OdriveCmd::kSetPosGain:
    case OdriveCmd::kSetVelGains:
    case OdriveCmd::kGetControllerError:
      return static_cast<OdriveCmd>(id);
  }
  return std::nullopt;
}

std::string Hex(uint64_t v) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  std::string s;
  do {
    s.insert(s.begin(), kDigits[v & 0xF]);
    v >>= 4;
  } while (v != 0);
  if (s.size() < 2) s.insert(s.begin(), '0');
  return "0x" + s;
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

}  // namespace

const char* ToString(OdriveCmd cmd) {
  switch (cmd) {
    case OdriveCmd::kHeartbeat:
      return "Heartbeat";
    case OdriveCmd::kEstop:
      return "Estop";
    case OdriveCmd::kGetMotorError:
      return "Get_Motor_Error";
    case OdriveCmd::kGetEncoderError:
      return "Get_Encoder_Error";
    case OdriveCmd::kSetAxisState:
      return "Set_Axis_State";
    case OdriveCmd::kGetEncoderEstimates:
      return "Get_Encoder_Estimates";
    case OdriveCmd::kSetControllerMode:
      return "Set_Controller_Mode";
    case OdriveCmd::kSetInputPos:
      return "Set_Input_Pos";
    case OdriveCmd::kSetInputVel:
      return "Set_Input_Vel";
    case OdriveCmd::kSetInputTorque:
      return "Set_Input_Torque";
    case OdriveCmd::kSetLimits:
      return "Set_Limits";
    case OdriveCmd::kGetIq:
      return "Get_Iq";
    case OdriveCmd::kClearErrors:
      return "Clear_Errors";
    case OdriveCmd::kSetPosGain:
      return "Set_Pos_Gain";
    case OdriveCmd::kSetVelGains:
      return "Set_Vel_Gains";
    case OdriveCmd::kGetControllerError:
      return "Get_Controller_Error";
  }
  return "?";
}

uint32_t OdriveFrameId(int node_id, OdriveCmd cmd) {
  GAITLAB_DEMAND(node_id >= 0 && node_id <= kOdriveMaxNodeId);
  return (static_cast<uint32_t>(node_id) << kOdriveCmdBits) | static_cast<uint32_t>(cmd);
}

std::string DescribeOdriveAxisError(uint32_t axis_error) {
  if (axis_error == 0) return "no error";
  static constexpr std::array<std::pair<uint32_t, const char*>, 12> kBits{{
      {kOdriveAxisErrorOverTemp, "over-temperature"},
      {kOdriveAxisErrorMotorFailed, "motor failed (see motor.error, Get_Motor_Error)"},
      {kOdriveAxisErrorEncoderFailed, "encoder failed (see encoder.error, Get_Encoder_Error)"},
      {kOdriveAxisErrorControllerFailed, "controller failed (see Get_Controller_Error)"},
      {kOdriveAxisErrorSensorlessFailed, "sensorless estimator failed"},
      {kOdriveAxisErrorInvalidState, "invalid state requested (is the axis calibrated?)"},
      {kOdriveAxisErrorWatchdogExpired, "watchdog timer expired"},
      {kOdriveAxisErrorMinEndstop, "min endstop pressed"},
      {kOdriveAxisErrorMaxEndstop, "max endstop pressed"},
      {kOdriveAxisErrorEstopRequested, "estop requested"},
      {kOdriveAxisErrorHomingWithoutEndstop, "homing without endstop"},
      {kOdriveAxisErrorUnknownPosition, "unknown position"},
  }};
  std::string out;
  uint32_t left = axis_error;
  for (const auto& [bit, name] : kBits) {
    if ((axis_error & bit) == 0) continue;
    if (!out.empty()) out += "; ";
    out += name;
    left &= ~bit;
  }
  if (left != 0) {
    if (!out.empty()) out += "; ";
    out += "axis error bits " + Hex(left) + " that firmware 0.5 does not define";
  }
  return out;
}

OdriveCmd CmdOf(const OdriveMessage& message) {
  return std::visit(
      Overloaded{
          [](const OdriveHeartbeat&) { return OdriveCmd::kHeartbeat; },
          [](const OdriveEstop&) { return OdriveCmd::kEstop; },
          [](const OdriveMotorError&) { return OdriveCmd::kGetMotorError; },
          [](const OdriveEncoderError&) { return OdriveCmd::kGetEncoderError; },
          [](const OdriveSetAxisState&) { return OdriveCmd::kSetAxisState; },
          [](const OdriveEncoderEstimates&) { return OdriveCmd::kGetEncoderEstimates; },
          [](const OdriveSetControllerMode&) { return OdriveCmd::kSetControllerMode; },
          [](const OdriveSetInputPos&) { return OdriveCmd::kSetInputPos; },
          [](const OdriveSetInputVel&) { return OdriveCmd::kSetInputVel; },
          [](const OdriveSetInputTorque&) { return OdriveCmd::kSetInputTorque; },
          [](const OdriveSetLimits&) { return OdriveCmd::kSetLimits; },
          [](const OdriveIq&) { return OdriveCmd::kGetIq; },
          [](const OdriveClearErrors&) { return OdriveCmd::kClearErrors; },
          [](const OdriveSetPosGain&) { return OdriveCmd::kSetPosGain; },
          [](const OdriveSetVelGains&) { return OdriveCmd::kSetVelGains; },
          [](const OdriveControllerError&) { return OdriveCmd::kGetControllerError; },
      },
      message);
}

CanFrame EncodeOdrive(int node_id, const OdriveMessage& message) {
  const OdriveCmd cmd = CmdOf(message);
  CanFrame f;
  f.id = OdriveFrameId(node_id, cmd);
  f.len = FieldBytes(cmd) == 0 ? 0 : kCanMaxLen;
  std::visit(Overloaded{
                 [&](const OdriveHeartbeat& m) {
                   Put(f, 0, m.axis_error);
                   f.data[4] = m.axis_state;
                   f.data[5] = m.motor_error ? 1 : 0;
                   f.data[6] = m.encoder_error ? 1 : 0;
                   f.data[7] = static_cast<uint8_t>((m.controller_error ? kControllerErrorBit : 0) |
                                                    (m.trajectory_done ? kTrajectoryDoneBit : 0));
                 },
                 [&](const OdriveEstop&) {},
                 [&](const OdriveMotorError& m) { Put(f, 0, m.error); },
                 [&](const OdriveEncoderError& m) { Put(f, 0, m.error); },
                 [&](const OdriveSetAxisState& m) { Put(f, 0, m.state); },
                 [&](const OdriveEncoderEstimates& m) {
                   Put(f, 0, m.pos_turns);
                   Put(f, 4, m.vel_turns_s);
                 },
                 [&](const OdriveSetControllerMode& m) {
                   Put(f, 0, m.control_mode);
                   Put(f, 4, m.input_mode);
                 },
                 [&](const OdriveSetInputPos& m) {
                   Put(f, 0, m.pos_turns);
                   Put(f, 4, Scaled(m.vel_ff_turns_s));
                   Put(f, 6, Scaled(m.torque_ff_nm));
                 },
                 [&](const OdriveSetInputVel& m) {
                   Put(f, 0, m.vel_turns_s);
                   Put(f, 4, m.torque_ff_nm);
                 },
                 [&](const OdriveSetInputTorque& m) { Put(f, 0, m.torque_nm); },
                 [&](const OdriveSetLimits& m) {
                   Put(f, 0, m.vel_limit_turns_s);
                   Put(f, 4, m.current_limit_a);
                 },
                 [&](const OdriveIq& m) {
                   Put(f, 0, m.setpoint_a);
                   Put(f, 4, m.measured_a);
                 },
                 [&](const OdriveClearErrors&) {},
                 [&](const OdriveSetPosGain& m) { Put(f, 0, m.pos_gain_1_s); },
                 [&](const OdriveSetVelGains& m) {
                   Put(f, 0, m.vel_gain);
                   Put(f, 4, m.vel_integrator_gain);
                 },
                 [&](const OdriveControllerError& m) { Put(f, 0, m.error); },
             },
             message);
  return f;
}

OdriveDecoded DecodeOdrive(const CanFrame& f) {
  OdriveDecoded d;
  if (f.error() || f.extended() || f.remote() || f.fd) {
    d.error = f.error()      ? "an error frame"
              : f.extended() ? "an extended id: gaitlab's CANSimple nodes use 11-bit ids"
              : f.remote()   ? "a remote request: gaitlab reads the cyclic messages only"
                             : "a CAN FD frame: CANSimple is classic CAN";
    return d;
  }
  d.node_id = static_cast<int>(f.can_id() >> kOdriveCmdBits);
  const uint32_t cmd_id = f.can_id() & kCmdMask;
  const std::optional<OdriveCmd> cmd = KnownCmd(cmd_id);
  if (!cmd) {
    d.error = "unknown command id " + Hex(cmd_id);
    return d;
  }
  if (f.len < FieldBytes(*cmd)) {
    d.error = std::string(ToString(*cmd)) + " needs " + std::to_string(FieldBytes(*cmd)) +
              " bytes, got " + std::to_string(f.len);
    return d;
  }
  switch (*cmd) {
    case OdriveCmd::kHeartbeat:
      d.message = OdriveHeartbeat{Get<uint32_t>(f, 0),
                                  f.data[4],
                                  f.data[5] != 0,
                                  f.data[6] != 0,
                                  (f.data[7] & kControllerErrorBit) != 0,
                                  (f.data[7] & kTrajectoryDoneBit) != 0};
      break;
    case OdriveCmd::kEstop:
      d.message = OdriveEstop{};
      break;
    case OdriveCmd::kGetMotorError:
      d.message = OdriveMotorError{Get<uint64_t>(f, 0)};
      break;
    case OdriveCmd::kGetEncoderError:
      d.message = OdriveEncoderError{Get<uint32_t>(f, 0)};
      break;
    case OdriveCmd::kSetAxisState:
      d.message = OdriveSetAxisState{Get<uint32_t>(f, 0)};
      break;
    case OdriveCmd::kGetEncoderEstimates:
      d.message = OdriveEncoderEstimates{Get<float>(f, 0), Get<float>(f, 4)};
      break;
    case OdriveCmd::kSetControllerMode:
      d.message = OdriveSetControllerMode{Get<int32_t>(f, 0), Get<int32_t>(f, 4)};
      break;
    case OdriveCmd::kSetInputPos:
      d.message = OdriveSetInputPos{Get<float>(f, 0), Unscaled(Get<int16_t>(f, 4)),
                                    Unscaled(Get<int16_t>(f, 6))};
      break;
    case OdriveCmd::kSetInputVel:
      d.message = OdriveSetInputVel{Get<float>(f, 0), Get<float>(f, 4)};
      break;
    case OdriveCmd::kSetInputTorque:
      d.message = OdriveSetInputTorque{Get<float>(f, 0)};
      break;
    case OdriveCmd::kSetLimits:
      d.message = OdriveSetLimits{Get<float>(f, 0), Get<float>(f, 4)};
      break;
    case OdriveCmd::kGetIq:
      d.message = OdriveIq{Get<float>(f, 0), Get<float>(f, 4)};
      break;
    case OdriveCmd::kClearErrors:
      d.message = OdriveClearErrors{};
      break;
    case OdriveCmd::kSetPosGain:
      d.message = OdriveSetPosGain{Get<float>(f, 0)};
      break;
    case OdriveCmd::kSetVelGains:
      d.message = OdriveSetVelGains{Get<float>(f, 0), Get<float>(f, 4)};
      break;
    case OdriveCmd::kGetControllerError:
      d.message = OdriveControllerError{Get<uint32_t>(f, 0)};
      break;
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// OdriveProtocol

OdriveWire OdriveWireOf(const MotorBusConfig& bus) {
  constexpr double kSPerMs = 1e-3;
  return {bus.odrive_heartbeat_rate_ms * kSPerMs, bus.odrive_torque_constant_nm_per_a};
}

OdriveProtocol::OdriveProtocol(const MotorBusConfig& bus, const sim2d::MotorConfig& motor)
    : bus_(bus), motor_(motor), wire_(OdriveWireOf(bus)) {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    GAITLAB_DEMAND(bus.can_id[j] >= 0 && bus.can_id[j] <= kOdriveMaxNodeId);
  }
}

int OdriveProtocol::JointOf(int node_id) const {
  for (int j = 0; j < sim2d::kNumJoints; ++j) {
    if (bus_.can_id[j] == node_id) return j;
  }
  return -1;
}

std::vector<CanFrame> OdriveProtocol::EnableFrames(int joint) const {
  const int n = Node(joint);
  const sim2d::OdriveFirmwareGains g =
      sim2d::OdriveFirmwareUnits(motor_.odrive(joint), motor_.gear_ratio[joint]);
  // current_lim × torque_constant is the drive's torque limit (motor.torque_limit_nm).
  const double current_limit_a = motor_.torque_limit_nm / wire_.torque_constant_nm_per_a;
  return {
      EncodeOdrive(n, OdriveClearErrors{}),
      EncodeOdrive(
          n, OdriveSetControllerMode{kOdriveControlModePosition, kOdriveInputModePassthrough}),
      EncodeOdrive(
          n, OdriveSetLimits{static_cast<float>(g.vel_limit), static_cast<float>(current_limit_a)}),
      EncodeOdrive(n, OdriveSetPosGain{static_cast<float>(g.pos_gain)}),
      EncodeOdrive(n, OdriveSetVelGains{static_cast<float>(g.vel_gain),
                                        static_cast<float>(g.vel_integrator_gain)}),
      EncodeOdrive(n, OdriveSetAxisState{kOdriveAxisStateClosedLoop}),
  };
}

std::vector<CanFrame> OdriveProtocol::DisableFrames(int joint) const {
  return {EncodeOdrive(Node(joint), OdriveSetAxisState{kOdriveAxisStateIdle})};
}

namespace {

OdriveSetInputPos InputPosFromJoint(const sim2d::JointMount& j, const sim2d::ImpedanceCommand& c) {
  return {static_cast<float>(sim2d::MotorPositionFromJoint(j, c.p_ref_rad) / kRadPerTurn),
          static_cast<float>(j.direction * j.gear_ratio * c.omega_ref_rad_s / kRadPerTurn),
          static_cast<float>(j.direction * c.tau_ff_nm / j.gear_ratio)};
}

}  // namespace

CanFrame OdriveProtocol::CommandFrame(int joint, const sim2d::ImpedanceCommand& command,
                                      bool* adjusted) const {
  if (adjusted != nullptr) *adjusted = false;
  return EncodeOdrive(Node(joint), InputPosFromJoint(motor_.mount(joint), command));
}

Feedback OdriveProtocol::Decode(const CanFrame& frame) const {
  Feedback feedback;
  if (frame.error() || frame.extended() || frame.remote() || frame.fd) return feedback;
  const int j = JointOf(static_cast<int>(frame.can_id() >> kOdriveCmdBits));
  if (j < 0) return feedback;
  const OdriveDecoded decoded = DecodeOdrive(frame);
  if (!decoded.message) {
    feedback.kind = Feedback::Kind::kRejected;
    return feedback;
  }
  const sim2d::JointMount mount = motor_.mount(j);
  feedback.joint = j;
  if (const auto* e = std::get_if<OdriveEncoderEstimates>(&*decoded.message)) {
    if (!std::isfinite(e->pos_turns) || !std::isfinite(e->vel_turns_s)) {
      feedback.kind = Feedback::Kind::kRejected;
      return feedback;
    }
    feedback.kind = Feedback::Kind::kReading;
    feedback.with_torque = false;
    feedback.reading.q_rad = sim2d::JointAngleFromMotor(mount, e->pos_turns * kRadPerTurn);
    feedback.reading.omega_rad_s =
        mount.direction * e->vel_turns_s * kRadPerTurn / mount.gear_ratio;
  } else if (const auto* iq = std::get_if<OdriveIq>(&*decoded.message)) {
    if (!std::isfinite(iq->measured_a)) {
      feedback.kind = Feedback::Kind::kRejected;
      return feedback;
    }
    feedback.kind = Feedback::Kind::kTorque;
    feedback.reading.tau_nm =
        mount.direction * mount.gear_ratio * iq->measured_a * wire_.torque_constant_nm_per_a;
  } else if (const auto* h = std::get_if<OdriveHeartbeat>(&*decoded.message)) {
    feedback.kind = Feedback::Kind::kStatus;
    // A sub-error flag without its axis bit still names the part that failed.
    uint32_t code = h->axis_error;
    if (h->motor_error) code |= kOdriveAxisErrorMotorFailed;
    if (h->encoder_error) code |= kOdriveAxisErrorEncoderFailed;
    if (h->controller_error) code |= kOdriveAxisErrorControllerFailed;
    feedback.reading.fault_code = code;
  } else {
    // The host's own commands (on a bus that echoes them) and error reports nobody asked for.
    feedback.joint = -1;
  }
  return feedback;
}

std::string OdriveProtocol::FaultName(uint32_t code) const {
  return "axis error " + Hex(code) + ": " + DescribeOdriveAxisError(code);
}

MotorRequest OdriveProtocol::DecodeRequest(const CanFrame& frame) const {
  MotorRequest request;
  if (frame.error() || frame.remote() || frame.extended() || frame.fd) return request;
  const int j = JointOf(static_cast<int>(frame.can_id() >> kOdriveCmdBits));
  if (j < 0) return request;
  request.joint = j;
  const OdriveDecoded decoded = DecodeOdrive(frame);
  if (!decoded.message) {
    request.kind = MotorRequest::Kind::kMalformed;
    return request;
  }
  const sim2d::JointMount mount = motor_.mount(j);
  std::visit(
      Overloaded{
          [&](const OdriveSetAxisState& m) {
            request.kind = m.state == kOdriveAxisStateClosedLoop ? MotorRequest::Kind::kEnable
                           : m.state == kOdriveAxisStateIdle     ? MotorRequest::Kind::kDisable
                                                                 : MotorRequest::Kind::kSetting;
          },
          [&](const OdriveEstop&) { request.kind = MotorRequest::Kind::kDisable; },
          [&](const OdriveSetInputPos& m) {
            request.kind = MotorRequest::Kind::kCommand;
            sim2d::ImpedanceCommand& c = request.command;
            c.p_ref_rad = sim2d::JointAngleFromMotor(mount, m.pos_turns * kRadPerTurn);
            c.omega_ref_rad_s = mount.direction * m.vel_ff_turns_s * kRadPerTurn / mount.gear_ratio;
            c.tau_ff_nm = mount.direction * mount.gear_ratio * m.torque_ff_nm;
          },
          [&](const OdriveSetControllerMode&) { request.kind = MotorRequest::Kind::kSetting; },
          [&](const OdriveSetInputVel&) { request.kind = MotorRequest::Kind::kSetting; },
          [&](const OdriveSetInputTorque&) { request.kind = MotorRequest::Kind::kSetting; },
          [&](const OdriveSetLimits&) { request.kind = MotorRequest::Kind::kSetting; },
          [&](const OdriveClearErrors&) { request.kind = MotorRequest::Kind::kSetting; },
          [&](const OdriveSetPosGain&) { request.kind = MotorRequest::Kind::kSetting; },
          [&](const OdriveSetVelGains&) { request.kind = MotorRequest::Kind::kSetting; },
          // What an axis sends (an echo of the motors' own traffic) asks nothing of a motor.
          [&](const auto&) {
            request.kind = MotorRequest::Kind::kNone;
            request.joint = -1;
          },
      },
      *decoded.message);
  return request;
}

std::vector<CanFrame> OdriveProtocol::EncodeReading(int joint, const MotorReading& reading) const {
  const sim2d::JointMount mount = motor_.mount(joint);
  const double p_turns = sim2d::MotorPositionFromJoint(mount, reading.q_rad) / kRadPerTurn;
  const double v_turns_s = mount.direction * mount.gear_ratio * reading.omega_rad_s / kRadPerTurn;
  const double iq_a =
      mount.direction * reading.tau_nm / mount.gear_ratio / wire_.torque_constant_nm_per_a;
  return {EncodeOdrive(Node(joint), OdriveEncoderEstimates{static_cast<float>(p_turns),
                                                           static_cast<float>(v_turns_s)}),
          EncodeOdrive(Node(joint), OdriveIq{static_cast<float>(iq_a), static_cast<float>(iq_a)})};
}

std::vector<CanFrame> OdriveProtocol::EncodeStatus(int joint, const MotorReading& reading,
                                                   bool closed_loop) const {
  OdriveHeartbeat h;
  h.axis_error = reading.fault_code.value_or(0);
  if (reading.temperature_c.value_or(0) >= kOdriveThermistorLimit_c) {
    // Firmware 0.5 disarms the motor (MOTOR_THERMISTOR_OVER_TEMP in motor.error) and flags it.
    h.axis_error |= kOdriveAxisErrorOverTemp | kOdriveAxisErrorMotorFailed;
  }
  h.motor_error = (h.axis_error & kOdriveAxisErrorMotorFailed) != 0;
  h.encoder_error = (h.axis_error & kOdriveAxisErrorEncoderFailed) != 0;
  h.controller_error = (h.axis_error & kOdriveAxisErrorControllerFailed) != 0;
  h.axis_state = static_cast<uint8_t>(closed_loop && h.axis_error == 0 ? kOdriveAxisStateClosedLoop
                                                                       : kOdriveAxisStateIdle);
  return {EncodeOdrive(Node(joint), h)};
}

void OdriveProtocol::Garble(CanFrame* frame, std::mt19937_64& rng) const {
  switch (static_cast<int>(rng() % kGarbleModes)) {
    case 0: {  // one flipped bit in the payload
      if (frame->len == 0) break;
      const int bit = static_cast<int>(rng() % (frame->len * kBitsPerByte));
      frame->data[bit / kBitsPerByte] ^= static_cast<uint8_t>(1u << (bit % kBitsPerByte));
      break;
    }
    case 1:  // cut short
      frame->len = static_cast<uint8_t>(rng() % kCanMaxLen);
      std::fill(frame->data.begin() + frame->len, frame->data.end(), 0);
      break;
    default:  // a command id CANSimple does not define
      frame->id = (frame->id & ~kCmdMask) | kUndefinedCmd;
      break;
  }
}

sim2d::ImpedanceCommand OdriveProtocol::CommandOverTheWire(
    const sim2d::MotorConfig& motor, int joint, const sim2d::ImpedanceCommand& command) const {
  const sim2d::JointMount mount = motor.mount(joint);
  const OdriveSetInputPos m = InputPosFromJoint(mount, command);
  sim2d::ImpedanceCommand c = command;
  c.p_ref_rad = sim2d::JointAngleFromMotor(mount, m.pos_turns * kRadPerTurn);
  c.omega_ref_rad_s =
      mount.direction * Unscaled(Scaled(m.vel_ff_turns_s)) * kRadPerTurn / mount.gear_ratio;
  c.tau_ff_nm = mount.direction * mount.gear_ratio * Unscaled(Scaled(m.torque_ff_nm));
  return c;
}

sim2d::JointReading OdriveProtocol::ReadingOverTheWire(const sim2d::MotorConfig& motor, int joint,
                                                       const sim2d::JointReading& truth) const {
  const sim2d::JointMount mount = motor.mount(joint);
  const auto p =
      static_cast<float>(sim2d::MotorPositionFromJoint(mount, truth.q_rad) / kRadPerTurn);
  const auto v =
      static_cast<float>(mount.direction * mount.gear_ratio * truth.omega_rad_s / kRadPerTurn);
  const auto iq = static_cast<float>(mount.direction * truth.tau_nm / mount.gear_ratio /
                                     wire_.torque_constant_nm_per_a);
  return {sim2d::JointAngleFromMotor(mount, p * kRadPerTurn),
          mount.direction * v * kRadPerTurn / mount.gear_ratio,
          mount.direction * mount.gear_ratio * iq * wire_.torque_constant_nm_per_a};
}

}  // namespace hw
