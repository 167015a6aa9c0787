#pragma once
/// ODrive's CANSimple protocol (docs/design.md §8), as ODrive firmware 0.5 (ODrive v3.6) speaks it:
/// odriverobotics/ODrive at f9b5419c, docs/can-protocol.rst (the message table is
/// docs/figures/can-protocol.csv), Firmware/communication/can/can_simple.{hpp,cpp} and the enums of
/// Firmware/odrive-interface.yaml (tools/odrive/enums.py).
///
/// A frame's 11-bit id is node_id << 5 | cmd_id, node ids 0…0x3F; every multi-byte value is little
/// endian, floats IEEE 754 single precision; the firmware sends 8-byte payloads (the DBC,
/// tools/odrive-cansimple.dbc, gives every message with signals 8 bytes, Estop and Clear_Errors 0):
///
///     0x01 Heartbeat             axis → u32 axis_error | u8 axis_state | u8 motor error flag
///                                       | u8 encoder error flag | u8 controller flags (bit 0
///                                       error, bit 7 trajectory done)
///     0x02 Estop                 host → (no payload): the axis disarms with ESTOP_REQUESTED
///     0x03 Get_Motor_Error       axis → u64 motor.error
///     0x04 Get_Encoder_Error     axis → u32 encoder.error
///     0x07 Set_Axis_State        host → u32 requested state (1 IDLE, 8 CLOSED_LOOP_CONTROL)
///     0x09 Get_Encoder_Estimates axis → f32 pos (turn) | f32 vel (turn/s)
///     0x0B Set_Controller_Mode   host → i32 control mode (3 position) | i32 input mode (1
///                                       passthrough)
///     0x0C Set_Input_Pos         host → f32 pos (turn) | i16 vel_ff (0.001 turn/s)
///                                       | i16 torque_ff (0.001 N·m)
///     0x0D Set_Input_Vel         host → f32 vel (turn/s) | f32 torque_ff (N·m)
///     0x0E Set_Input_Torque      host → f32 torque (N·m)
///     0x0F Set_Limits            host → f32 vel_limit (turn/s) | f32 current_lim (A)
///     0x14 Get_Iq                axis → f32 Iq setpoint (A) | f32 Iq measured (A)
///     0x18 Clear_Errors          host → (no payload)
///     0x1A Set_Pos_Gain          host → f32 pos_gain ((turn/s)/turn)
///     0x1B Set_Vel_Gains         host → f32 vel_gain (N·m/(turn/s)) | f32 vel_integrator_gain
///                                       (N·m/(turn/s·s))
///     0x1D Get_Controller_Error  axis → u32 controller.error
///
/// Heartbeat, Get_Encoder_Estimates and Get_Iq are cyclic: the axis sends them every
/// heartbeat_rate_ms, encoder_rate_ms and iq_rate_ms (axis.config.can; firmware defaults 100, 10
/// and 0 ms, gaitlab needs Iq on), whether or not it is in closed loop. A scaled field is read as
/// raw · 0.001f (can_helpers.hpp's can_getSignal); gaitlab writes it rounded to the nearest count
/// (the firmware's own can_setSignal truncates the single-precision quotient, which would send
/// 1.5 turn/s as 1499).
///
/// The values are the motor's: turns of the rotor and its torque. OdriveProtocol puts the codec
/// behind the hw::MotorProtocol seam with the motors' mounting (sim2d::JointMount) and the torque
/// constant that turns Iq into a torque.

#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "hw/can_frame.h"
#include "hw/motor_bus.h"
#include "hw/motor_protocol.h"
#include "sim2d/motor.h"

namespace hw {

/// The CANSimple command ids gaitlab speaks (can_simple.hpp's MSG_* enum).
enum class OdriveCmd : uint8_t {
  kHeartbeat = 0x01,
  kEstop = 0x02,
  kGetMotorError = 0x03,
  kGetEncoderError = 0x04,
  kSetAxisState = 0x07,
  kGetEncoderEstimates = 0x09,
  kSetControllerMode = 0x0B,
  kSetInputPos = 0x0C,
  kSetInputVel = 0x0D,
  kSetInputTorque = 0x0E,
  kSetLimits = 0x0F,
  kGetIq = 0x14,
  kClearErrors = 0x18,
  kSetPosGain = 0x1A,
  kSetVelGains = 0x1B,
  kGetControllerError = 0x1D,
};

/// The message's name as the protocol document gives it, e.g. "Set_Input_Pos".
const char* ToString(OdriveCmd cmd);

/// Node ids are the id's upper 6 bits.
inline constexpr int kOdriveMaxNodeId = 0x3F;
inline constexpr int kOdriveCmdBits = 5;
/// The id of command `cmd` to or from node `node_id` (0…kOdriveMaxNodeId, demanded).
uint32_t OdriveFrameId(int node_id, OdriveCmd cmd);

/// AxisState values (odrive-interface.yaml, ODrive.Axis.AxisState).
inline constexpr uint32_t kOdriveAxisStateIdle = 1;
inline constexpr uint32_t kOdriveAxisStateClosedLoop = 8;
/// ControlMode and InputMode values (ODrive.Controller.ControlMode / InputMode).
inline constexpr int32_t kOdriveControlModePosition = 3;
inline constexpr int32_t kOdriveInputModePassthrough = 1;
/// Axis error bits (ODrive.Axis.Error; tools/odrive/enums.py AXIS_ERROR_*).
inline constexpr uint32_t kOdriveAxisErrorInvalidState = 0x00000001;
inline constexpr uint32_t kOdriveAxisErrorMotorFailed = 0x00000040;
inline constexpr uint32_t kOdriveAxisErrorSensorlessFailed = 0x00000080;
inline constexpr uint32_t kOdriveAxisErrorEncoderFailed = 0x00000100;
inline constexpr uint32_t kOdriveAxisErrorControllerFailed = 0x00000200;
inline constexpr uint32_t kOdriveAxisErrorWatchdogExpired = 0x00000800;
inline constexpr uint32_t kOdriveAxisErrorMinEndstop = 0x00001000;
inline constexpr uint32_t kOdriveAxisErrorMaxEndstop = 0x00002000;
inline constexpr uint32_t kOdriveAxisErrorEstopRequested = 0x00004000;
inline constexpr uint32_t kOdriveAxisErrorHomingWithoutEndstop = 0x00020000;
inline constexpr uint32_t kOdriveAxisErrorOverTemp = 0x00040000;
inline constexpr uint32_t kOdriveAxisErrorUnknownPosition = 0x00080000;
/// The motor's and the inverter's thermistors disarm the axis above temp_limit_upper, 120 °C by
/// default (Firmware/MotorControl/thermistor.hpp).
inline constexpr int kOdriveThermistorLimit_c = 120;

/// The names of an axis error's bits, e.g. "over-temperature; motor failed"; "no error" for 0,
/// and the undefined bits in hex.
std::string DescribeOdriveAxisError(uint32_t axis_error);

// The messages, each with its command's fields in the firmware's units.
struct OdriveHeartbeat {
  uint32_t axis_error = 0;
  uint8_t axis_state = 0;
  bool motor_error = false;       ///< motor.error ≠ 0
  bool encoder_error = false;     ///< encoder.error ≠ 0
  bool controller_error = false;  ///< controller.error ≠ 0
  bool trajectory_done = false;
};
struct OdriveEstop {};
struct OdriveMotorError {
  uint64_t error = 0;
};
struct OdriveEncoderError {
  uint32_t error = 0;
};
struct OdriveSetAxisState {
  uint32_t state = 0;
};
struct OdriveEncoderEstimates {
  float pos_turns = 0.0f;
  float vel_turns_s = 0.0f;
};
struct OdriveSetControllerMode {
  int32_t control_mode = 0;
  int32_t input_mode = 0;
};
struct OdriveSetInputPos {
  float pos_turns = 0.0f;
  float vel_ff_turns_s = 0.0f;  ///< on the wire in 0.001 turn/s, ±32.767
  float torque_ff_nm = 0.0f;    ///< on the wire in 0.001 N·m, ±32.767
};
struct OdriveSetInputVel {
  float vel_turns_s = 0.0f;
  float torque_ff_nm = 0.0f;
};
struct OdriveSetInputTorque {
  float torque_nm = 0.0f;
};
struct OdriveSetLimits {
  float vel_limit_turns_s = 0.0f;
  float current_limit_a = 0.0f;
};
struct OdriveIq {
  float setpoint_a = 0.0f;
  float measured_a = 0.0f;
};
struct OdriveClearErrors {};
struct OdriveSetPosGain {
  float pos_gain_1_s = 0.0f;  ///< (turn/s)/turn
};
struct OdriveSetVelGains {
  float vel_gain = 0.0f;             ///< N·m/(turn/s)
  float vel_integrator_gain = 0.0f;  ///< N·m/(turn/s·s)
};
struct OdriveControllerError {
  uint32_t error = 0;
};

/// One CANSimple message; the alternative names the command.
using OdriveMessage =
    std::variant<OdriveHeartbeat, OdriveEstop, OdriveMotorError, OdriveEncoderError,
                 OdriveSetAxisState, OdriveEncoderEstimates, OdriveSetControllerMode,
                 OdriveSetInputPos, OdriveSetInputVel, OdriveSetInputTorque, OdriveSetLimits,
                 OdriveIq, OdriveClearErrors, OdriveSetPosGain, OdriveSetVelGains,
                 OdriveControllerError>;

/// The command a message is.
OdriveCmd CmdOf(const OdriveMessage& message);

/// The frame of `message` to or from node `node_id` (demanded in 0…kOdriveMaxNodeId): a standard
/// data frame, 8 bytes (0 for Estop and Clear_Errors). A scaled field out of its int16 range is
/// clamped to it.
CanFrame EncodeOdrive(int node_id, const OdriveMessage& message);

/// What a frame is in CANSimple terms.
struct OdriveDecoded {
  int node_id = -1;                      ///< when the id is a standard one
  std::optional<OdriveMessage> message;  ///< when the frame is one gaitlab reads
  std::string error;                     ///< else why not, e.g. "unknown command id 0x05"
};

/// Decodes a frame: an extended, remote or FD frame, an unknown command id, or a payload shorter
/// than its command's fields is refused with the reason in `error`.
OdriveDecoded DecodeOdrive(const CanFrame& frame);

/// The drive's side of the wire besides the frames and the motor section: the `real` section's
/// odrive_* keys (hw::MotorBusConfig), what the axes were configured with.
struct OdriveWire {
  double heartbeat_period_s = 0.100;
  double torque_constant_nm_per_a = 0.04;
};
OdriveWire OdriveWireOf(const MotorBusConfig& bus);

/// CANSimple behind the seam. Each joint's motor is the axis whose node id is the bus's can_id;
/// its readings are cyclic (kCyclic): Encoder_Estimates (angle, speed), Get_Iq (torque = Iq ·
/// torque constant) and the Heartbeat (status).
///
/// Enable: Clear_Errors, Set_Controller_Mode (position, passthrough), Set_Limits (the motor
/// section's odrive_vel_limit_rad_s, and torque_limit_nm as a current through the torque constant),
/// Set_Pos_Gain, Set_Vel_Gains (the motor section's odrive_* gains in the firmware's units,
/// sim2d::OdriveFirmwareUnits), Set_Axis_State CLOSED_LOOP_CONTROL. CANSimple 0.5 has no message
/// for vel_integrator_limit or enable_vel_limit: those are the axis's own configuration. Disable:
/// Set_Axis_State IDLE (the motor goes limp). A command is Set_Input_Pos(p_ref, ω_ref, τ_ff) in the
/// motor's terms; the command's kp and kd are not sent: the drive's cascade runs on the gains sent
/// at enable. The readings come every motor.odrive_feedback_period_s (encoder_rate_ms; iq_rate_ms
/// must be the same).
class OdriveProtocol final : public MotorProtocol {
 public:
  /// The bus's node ids (demanded 0–63) and odrive_* keys, the motor section's mounting, cascade
  /// gains and feedback period.
  OdriveProtocol(const MotorBusConfig& bus, const sim2d::MotorConfig& motor);

  const char* name() const override { return "ODrive CANSimple"; }
  FeedbackMode feedback_mode() const override { return FeedbackMode::kCyclic; }
  double reading_period_s() const override { return motor_.odrive_feedback_period_s; }
  double status_period_s() const override { return wire_.heartbeat_period_s; }
  /// A Set_Input_Pos holds the angle it names: a hold needs the measured angle.
  bool hold_needs_angle() const override { return true; }
  std::vector<CanFrame> EnableFrames(int joint) const override;
  std::vector<CanFrame> DisableFrames(int joint) const override;
  /// Set_Input_Pos; `*adjusted` is false (no reserved patterns).
  CanFrame CommandFrame(int joint, const sim2d::ImpedanceCommand& command,
                        bool* adjusted = nullptr) const override;
  /// From a node of the bus: Encoder_Estimates is a reading (without torque), Get_Iq the torque,
  /// the Heartbeat the status (fault code: the axis error); a short frame or an unknown command id
  /// is rejected; the host's own commands and the other error reports are ignored.
  Feedback Decode(const CanFrame& frame) const override;
  /// DescribeOdriveAxisError.
  std::string FaultName(uint32_t code) const override;
  /// CANSimple reports no temperature: the drive's thermistors raise an axis error instead.
  int lowest_temperature_c() const override { return kLowestTemperature_c; }
  /// Set_Axis_State CLOSED_LOOP is an enable, IDLE and Estop a disable, Set_Input_Pos a command
  /// (kp, kd 0: not on the wire); the other settings are kSetting; a short frame or another
  /// command is malformed.
  MotorRequest DecodeRequest(const CanFrame& frame) const override;
  /// Encoder_Estimates and Get_Iq.
  std::vector<CanFrame> EncodeReading(int joint, const MotorReading& reading) const override;
  /// The Heartbeat: axis_error the reading's fault code, plus OVER_TEMP at the thermistor limit;
  /// an axis with an error is IDLE (the firmware disarms it), else in `closed_loop`'s state.
  std::vector<CanFrame> EncodeStatus(int joint, const MotorReading& reading,
                                     bool closed_loop) const override;
  /// One of: a flipped bit in the floats, a cut length, another command id.
  void Garble(CanFrame* frame, std::mt19937_64& rng) const override;

  /// The command through Set_Input_Pos's fields (the float position, the int16 speed and torque);
  /// kp and kd as given.
  sim2d::ImpedanceCommand CommandOverTheWire(const sim2d::MotorConfig& motor, int joint,
                                             const sim2d::ImpedanceCommand& command) const override;
  /// The angle and speed through Encoder_Estimates' floats, the torque through Get_Iq's.
  sim2d::JointReading ReadingOverTheWire(const sim2d::MotorConfig& motor, int joint,
                                         const sim2d::JointReading& truth) const override;

  const OdriveWire& wire() const { return wire_; }

 private:
  // Nothing below the sensor's range can be reported: no temperature is.
  static constexpr int kLowestTemperature_c = -273;

  int JointOf(int node_id) const;
  int Node(int joint) const { return bus_.can_id[joint]; }

  MotorBusConfig bus_;
  sim2d::MotorConfig motor_;
  OdriveWire wire_;
};

}  // namespace hw
