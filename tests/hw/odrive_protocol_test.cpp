// The CANSimple codec against ODrive's own document and firmware: odriverobotics/ODrive at commit
// f9b5419c820c6fb2f609322a5131cdf8c5f71657, docs/can-protocol.rst (ids, little endian), the
// message table docs/figures/can-protocol.csv (start bytes, types, factors),
// Firmware/communication/can/can_simple.{hpp,cpp} (command ids, the heartbeat's bytes,
// Set_Input_Pos' int16 fields) and tools/odrive/enums.py (axis states, control and input modes,
// axis errors). Every byte vector below is written out by hand from those files: IEEE 754 singles
// little endian (1.0f = 3F800000 → 00 00 80 3F).

#include "hw/odrive_protocol.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "base/fields.h"
#include "hw/motor_bus.h"

namespace hw {
namespace {

constexpr int kNode = 1;

CanFrame Frame(uint32_t id, std::vector<uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  return f;
}

// A message's frame both ways: it encodes to `expected` and `expected` decodes back to it.
template <class M>
M RoundTrip(const M& message, const CanFrame& expected) {
  const CanFrame encoded = EncodeOdrive(kNode, message);
  EXPECT_EQ(encoded, expected) << ToString(CmdOf(message));
  const OdriveDecoded decoded = DecodeOdrive(expected);
  EXPECT_TRUE(decoded.error.empty()) << decoded.error;
  EXPECT_EQ(decoded.node_id, kNode);
  EXPECT_TRUE(decoded.message && std::holds_alternative<M>(*decoded.message));
  return decoded.message ? std::get<M>(*decoded.message) : M{};
}

// can-protocol.rst: "an Axis ID of 0x01 with a command of 0x0C would be result in 0x2C".
TEST(OdriveCodecTest, FrameIdIsNodeShiftedByFiveOrCommand) {
  EXPECT_EQ(OdriveFrameId(1, OdriveCmd::kSetInputPos), 0x2Cu);
  EXPECT_EQ(OdriveFrameId(0x3F, OdriveCmd::kGetControllerError), 0x7FDu);
  EXPECT_EQ(OdriveFrameId(3, OdriveCmd::kHeartbeat), 0x61u);
}

// can_simple.hpp's enum, from MSG_CO_NMT_CTRL = 0x000 on.
TEST(OdriveCodecTest, CommandIdsAreTheFirmwares) {
  EXPECT_EQ(static_cast<int>(OdriveCmd::kHeartbeat), 0x01);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kEstop), 0x02);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kGetMotorError), 0x03);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kGetEncoderError), 0x04);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kSetAxisState), 0x07);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kGetEncoderEstimates), 0x09);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kSetControllerMode), 0x0B);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kSetInputPos), 0x0C);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kSetInputVel), 0x0D);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kSetInputTorque), 0x0E);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kSetLimits), 0x0F);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kGetIq), 0x14);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kClearErrors), 0x18);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kSetPosGain), 0x1A);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kSetVelGains), 0x1B);
  EXPECT_EQ(static_cast<int>(OdriveCmd::kGetControllerError), 0x1D);
  // enums.py
  EXPECT_EQ(kOdriveAxisStateIdle, 1u);
  EXPECT_EQ(kOdriveAxisStateClosedLoop, 8u);
  EXPECT_EQ(kOdriveControlModePosition, 3);
  EXPECT_EQ(kOdriveInputModePassthrough, 1);
  EXPECT_EQ(kOdriveAxisErrorMotorFailed, 0x40u);
  EXPECT_EQ(kOdriveAxisErrorOverTemp, 0x40000u);
}

// send_heartbeat: axis.error_ at bit 0 (32), current_state_ at 32 (8), the motor flag byte 5, the
// encoder flag byte 6, the controller flag byte 7 bit 0, trajectory done byte 7 bit 7.
TEST(OdriveCodecTest, HeartbeatBothWays) {
  OdriveHeartbeat h;
  h.axis_error = kOdriveAxisErrorOverTemp | kOdriveAxisErrorMotorFailed;
  h.axis_state = 1;
  h.motor_error = true;
  h.trajectory_done = true;
  const OdriveHeartbeat back =
      RoundTrip(h, Frame(0x21, {0x40, 0x00, 0x04, 0x00, 0x01, 0x01, 0x00, 0x80}));
  EXPECT_EQ(back.axis_error, 0x40040u);
  EXPECT_EQ(back.axis_state, 1);
  EXPECT_TRUE(back.motor_error);
  EXPECT_FALSE(back.encoder_error);
  EXPECT_FALSE(back.controller_error);
  EXPECT_TRUE(back.trajectory_done);
  OdriveHeartbeat closed;
  closed.axis_state = 8;
  closed.encoder_error = true;
  closed.controller_error = true;
  const OdriveHeartbeat back2 =
      RoundTrip(closed, Frame(0x21, {0x00, 0x00, 0x00, 0x00, 0x08, 0x00, 0x01, 0x01}));
  EXPECT_TRUE(back2.encoder_error);
  EXPECT_TRUE(back2.controller_error);
  EXPECT_FALSE(back2.trajectory_done);
}

// Get_Encoder_Estimates: pos at 0 and vel at 32, IEEE 754 floats.
TEST(OdriveCodecTest, EncoderEstimatesBothWays) {
  const OdriveEncoderEstimates e =
      RoundTrip(OdriveEncoderEstimates{0.25f, -1.0f},
                Frame(0x29, {0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0x80, 0xBF}));
  EXPECT_EQ(e.pos_turns, 0.25f);
  EXPECT_EQ(e.vel_turns_s, -1.0f);
}

// Set_Input_Pos: Input_Pos float at 0, Vel_FF int16 at 4 and Torque_FF int16 at 6, factor 0.001:
// 1.5 turn/s → 1500 = 0x05DC, −0.25 N·m → −250 = 0xFF06.
TEST(OdriveCodecTest, InputPosBothWaysWithThousandths) {
  const OdriveSetInputPos p =
      RoundTrip(OdriveSetInputPos{1.0f, 1.5f, -0.25f},
                Frame(0x2C, {0x00, 0x00, 0x80, 0x3F, 0xDC, 0x05, 0x06, 0xFF}));
  EXPECT_EQ(p.pos_turns, 1.0f);
  EXPECT_FLOAT_EQ(p.vel_ff_turns_s, 1.5f);
  EXPECT_FLOAT_EQ(p.torque_ff_nm, -0.25f);
  // Past ±32.767 the int16 fields saturate: 40 turn/s → 0x7FFF, −40 N·m → 0x8000.
  EXPECT_EQ(EncodeOdrive(kNode, OdriveSetInputPos{0.0f, 40.0f, -40.0f}),
            Frame(0x2C, {0x00, 0x00, 0x00, 0x00, 0xFF, 0x7F, 0x00, 0x80}));
}

TEST(OdriveCodecTest, AxisStateControllerModeAndInputsBothWays) {
  EXPECT_EQ(RoundTrip(OdriveSetAxisState{8},
                      Frame(0x27, {0x08, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}))
                .state,
            8u);
  const OdriveSetControllerMode m = RoundTrip(
      OdriveSetControllerMode{3, 1}, Frame(0x2B, {0x03, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00}));
  EXPECT_EQ(m.control_mode, 3);
  EXPECT_EQ(m.input_mode, 1);
  const OdriveSetInputVel v = RoundTrip(
      OdriveSetInputVel{1.0f, 0.5f}, Frame(0x2D, {0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x3F}));
  EXPECT_EQ(v.vel_turns_s, 1.0f);
  EXPECT_EQ(v.torque_ff_nm, 0.5f);
  EXPECT_EQ(RoundTrip(OdriveSetInputTorque{-1.0f},
                      Frame(0x2E, {0x00, 0x00, 0x80, 0xBF, 0x00, 0x00, 0x00, 0x00}))
                .torque_nm,
            -1.0f);
}

// Set_Limits (vel_limit, current_lim), Set_Pos_Gain, Set_Vel_Gains at the firmware's defaults
// (controller.hpp: 20, 1/6, 2/6; motor.hpp: 10 A): 1/6f = 3E2AAAAB, 1/3f = 3EAAAAAB.
TEST(OdriveCodecTest, LimitsAndGainsBothWays) {
  const OdriveSetLimits l = RoundTrip(
      OdriveSetLimits{2.0f, 10.0f}, Frame(0x2F, {0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x20, 0x41}));
  EXPECT_EQ(l.vel_limit_turns_s, 2.0f);
  EXPECT_EQ(l.current_limit_a, 10.0f);
  EXPECT_EQ(RoundTrip(OdriveSetPosGain{20.0f},
                      Frame(0x3A, {0x00, 0x00, 0xA0, 0x41, 0x00, 0x00, 0x00, 0x00}))
                .pos_gain_1_s,
            20.0f);
  const OdriveSetVelGains g =
      RoundTrip(OdriveSetVelGains{1.0f / 6.0f, 2.0f / 6.0f},
                Frame(0x3B, {0xAB, 0xAA, 0x2A, 0x3E, 0xAB, 0xAA, 0xAA, 0x3E}));
  EXPECT_EQ(g.vel_gain, 1.0f / 6.0f);
  EXPECT_EQ(g.vel_integrator_gain, 2.0f / 6.0f);
}

// Get_Iq (setpoint at 0, measured at 32), the error reports (Get_Motor_Error 64 bits, the others
// 32), and the two commands without payload (the DBC's 0-byte Estop and Clear_Errors).
TEST(OdriveCodecTest, IqErrorsEstopAndClearErrorsBothWays) {
  const OdriveIq iq = RoundTrip(OdriveIq{1.5f, -2.0f},
                                Frame(0x34, {0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x00, 0xC0}));
  EXPECT_EQ(iq.setpoint_a, 1.5f);
  EXPECT_EQ(iq.measured_a, -2.0f);
  // MOTOR_ERROR_MOTOR_THERMISTOR_OVER_TEMP = 0x20000.
  EXPECT_EQ(RoundTrip(OdriveMotorError{0x20000},
                      Frame(0x23, {0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00}))
                .error,
            0x20000u);
  EXPECT_EQ(RoundTrip(OdriveEncoderError{0x102},
                      Frame(0x24, {0x02, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}))
                .error,
            0x102u);
  EXPECT_EQ(RoundTrip(OdriveControllerError{0x1},
                      Frame(0x3D, {0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}))
                .error,
            1u);
  RoundTrip(OdriveEstop{}, Frame(0x22, {}));
  RoundTrip(OdriveClearErrors{}, Frame(0x38, {}));
}

TEST(OdriveCodecTest, UnknownCommandsShortFramesAndOtherKindsAreRefusedByName) {
  // 0x05 (Get_Sensorless_Error) and 0x1F are not messages gaitlab reads.
  EXPECT_EQ(DecodeOdrive(Frame(0x25, {0, 0, 0, 0, 0, 0, 0, 0})).error, "unknown command id 0x05");
  EXPECT_EQ(DecodeOdrive(Frame(0x3F, {})).error, "unknown command id 0x1F");
  EXPECT_EQ(DecodeOdrive(Frame(0x21, {0x00, 0x00, 0x00})).error, "Heartbeat needs 8 bytes, got 3");
  EXPECT_EQ(DecodeOdrive(Frame(0x29, {0, 0, 0, 0, 0, 0, 0})).error,
            "Get_Encoder_Estimates needs 8 bytes, got 7");
  // Set_Axis_State's one field spans 4 bytes: python's struct.pack('<I') frame is enough.
  EXPECT_TRUE(DecodeOdrive(Frame(0x27, {0x01, 0x00, 0x00, 0x00})).error.empty());
  EXPECT_EQ(DecodeOdrive(Frame(0x27, {0x01, 0x00})).error, "Set_Axis_State needs 4 bytes, got 2");
  CanFrame extended = Frame(0x29 | kCanEffFlag, {0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_NE(DecodeOdrive(extended).error.find("extended id"), std::string::npos);
  CanFrame remote = Frame(0x29 | kCanRtrFlag, {});
  EXPECT_NE(DecodeOdrive(remote).error.find("remote request"), std::string::npos);
  EXPECT_FALSE(DecodeOdrive(remote).message);
}

TEST(OdriveCodecTest, AxisErrorsHaveNames) {
  EXPECT_EQ(DescribeOdriveAxisError(0), "no error");
  EXPECT_EQ(DescribeOdriveAxisError(kOdriveAxisErrorOverTemp), "over-temperature");
  EXPECT_NE(DescribeOdriveAxisError(kOdriveAxisErrorEncoderFailed).find("encoder failed"),
            std::string::npos);
  EXPECT_NE(DescribeOdriveAxisError(kOdriveAxisErrorWatchdogExpired).find("watchdog"),
            std::string::npos);
  // Bit 1 is not defined in firmware 0.5.
  EXPECT_NE(DescribeOdriveAxisError(0x2).find("0x02"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The protocol behind the seam: nodes, mounting, turns.

MotorBusConfig OdriveBus() {
  MotorBusConfig bus;
  bus.protocol = "odrive";
  bus.can_id = {1, 2, 3};
  return bus;
}

sim2d::MotorConfig GearedMotor() {
  sim2d::MotorConfig m;
  m.direction = {1, -1, 1};
  m.gear_ratio = {1.0, 2.0, 1.0};
  m.zero_offset_rad = {0.0, 0.1, 0.0};
  return m;
}

TEST(OdriveProtocolTest, MakeMotorProtocolPicksItByTheProtocolKey) {
  EXPECT_STREQ(MakeMotorProtocol(OdriveBus(), {})->name(), "ODrive CANSimple");
  EXPECT_STREQ(MakeMotorProtocol(MotorBusConfig{}, {})->name(), "MIT");
  EXPECT_EQ(MakeMotorProtocol(OdriveBus(), {})->feedback_mode(), FeedbackMode::kCyclic);
}

TEST(OdriveProtocolTest, NodeIdsPastSixBitsAreRefusedByTheConfig) {
  MotorBusConfig bus = OdriveBus();
  bus.can_id = {1, 2, 64};
  try {
    base::Check(bus, "real");
    FAIL() << "expected InvalidField";
  } catch (const base::InvalidField& e) {
    EXPECT_NE(std::string(e.what()).find("63"), std::string::npos) << e.what();
  }
  bus.can_id = {0, 2, 63};  // node 0 is an ODrive's default
  EXPECT_NO_THROW(base::Check(bus, "real"));
}

// The motor section's odrive_* defaults are the firmware's (pos_gain 20, vel_gain 1/6, 1/3,
// vel_limit 2 turn/s) in joint-side SI; at gear ratio 1 they go out as the firmware's numbers. The
// AK80-9's 18 N·m over the default torque constant 0.04 N·m/A is a 450 A current limit
// (450.0f = 43E10000).
TEST(OdriveProtocolTest, EnableSetsModeLimitsGainsThenClosedLoopAndDisableGoesIdle) {
  const OdriveProtocol odrive(OdriveBus(), sim2d::MotorConfig{});
  const std::vector<CanFrame> enable = odrive.EnableFrames(1);  // node 2: ids 0x40 | cmd
  ASSERT_EQ(enable.size(), 6u);
  EXPECT_EQ(enable[0], Frame(0x58, {}));  // Clear_Errors
  EXPECT_EQ(enable[1], Frame(0x4B, {0x03, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00}));
  EXPECT_EQ(enable[2], Frame(0x4F, {0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0xE1, 0x43}));
  EXPECT_EQ(enable[3], Frame(0x5A, {0x00, 0x00, 0xA0, 0x41, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(enable[4], Frame(0x5B, {0xAB, 0xAA, 0x2A, 0x3E, 0xAB, 0xAA, 0xAA, 0x3E}));
  EXPECT_EQ(enable[5], Frame(0x47, {0x08, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}));
  const std::vector<CanFrame> disable = odrive.DisableFrames(2);
  ASSERT_EQ(disable.size(), 1u);
  EXPECT_EQ(disable[0], Frame(0x67, {0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(odrive.DecodeRequest(enable[5]).kind, MotorRequest::Kind::kEnable);
  EXPECT_EQ(odrive.DecodeRequest(disable[0]).kind, MotorRequest::Kind::kDisable);
  EXPECT_EQ(odrive.DecodeRequest(EncodeOdrive(3, OdriveEstop{})).kind,
            MotorRequest::Kind::kDisable);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(odrive.DecodeRequest(enable[i]).kind, MotorRequest::Kind::kSetting) << i;
  }
}

// The motor section's joint-side gains go out in the firmware's units at the drive
// (sim2d::OdriveFirmwareUnits): through J2's 2:1 reduction vel_gain 5 N·m·s/rad is 5·2π/4 N·m per
// turn/s, vel_limit 4π rad/s is 4 turn/s.
TEST(OdriveProtocolTest, GainsGoOutInTheFirmwaresUnitsAtTheDrive) {
  sim2d::MotorConfig motor = GearedMotor();
  motor.model = "odrive_cascade";
  motor.odrive_vel_gain_nm_s_per_rad = {5.0, 5.0, 5.0};
  const OdriveProtocol odrive(OdriveBus(), motor);
  const std::vector<CanFrame> enable = odrive.EnableFrames(1);
  const auto limits = std::get<OdriveSetLimits>(*DecodeOdrive(enable[2]).message);
  const auto pos = std::get<OdriveSetPosGain>(*DecodeOdrive(enable[3]).message);
  const auto vel = std::get<OdriveSetVelGains>(*DecodeOdrive(enable[4]).message);
  EXPECT_FLOAT_EQ(limits.vel_limit_turns_s, 4.0f);
  EXPECT_FLOAT_EQ(limits.current_limit_a, 18.0f / 0.04f);
  EXPECT_FLOAT_EQ(pos.pos_gain_1_s, 20.0f);
  EXPECT_FLOAT_EQ(vel.vel_gain, static_cast<float>(5.0 * 2.0 * std::numbers::pi / 4.0));
  EXPECT_FLOAT_EQ(vel.vel_integrator_gain, static_cast<float>(1.0 / 3.0 / 4.0));
}

// Joint J2 turns its motor through a 2:1 reduction the other way round, zero at 0.1 rad: a joint
// angle of 0.1 − π/2 rad is a motor angle of +π rad, half a turn.
TEST(OdriveProtocolTest, CommandsAreSetInputPosInTurnsAtTheMotor) {
  const OdriveProtocol odrive(OdriveBus(), GearedMotor());
  sim2d::ImpedanceCommand c;
  c.p_ref_rad = 0.1 - std::numbers::pi / 2;
  c.omega_ref_rad_s = -0.75 * std::numbers::pi;  // motor: +1.5π rad/s = 0.75 turn/s
  c.tau_ff_nm = 1.0;                             // motor: −0.5 N·m
  c.kp_nm_per_rad = 123.0;                       // not on the wire
  bool adjusted = true;
  const CanFrame f = odrive.CommandFrame(1, c, &adjusted);
  EXPECT_FALSE(adjusted);
  // 0.5f = 3F000000; 750 = 0x02EE; −500 = 0xFE0C.
  EXPECT_EQ(f, Frame(0x4C, {0x00, 0x00, 0x00, 0x3F, 0xEE, 0x02, 0x0C, 0xFE}));
  const MotorRequest r = odrive.DecodeRequest(f);
  ASSERT_EQ(r.kind, MotorRequest::Kind::kCommand);
  EXPECT_NEAR(r.command.p_ref_rad, c.p_ref_rad, 1e-6);
  EXPECT_NEAR(r.command.omega_ref_rad_s, c.omega_ref_rad_s, 1e-5);
  EXPECT_NEAR(r.command.tau_ff_nm, c.tau_ff_nm, 1e-6);
  // The wire model is the same fields' round trip, kp and kd left as they were.
  const sim2d::ImpedanceCommand wire = odrive.CommandOverTheWire(GearedMotor(), 1, c);
  EXPECT_EQ(wire.p_ref_rad, r.command.p_ref_rad);
  EXPECT_EQ(wire.omega_ref_rad_s, r.command.omega_ref_rad_s);
  EXPECT_EQ(wire.tau_ff_nm, r.command.tau_ff_nm);
  EXPECT_EQ(wire.kp_nm_per_rad, 123.0);
}

TEST(OdriveProtocolTest, EstimatesIqAndHeartbeatDecodeToReadingTorqueAndStatus) {
  MotorBusConfig bus = OdriveBus();
  bus.odrive_torque_constant_nm_per_a = 0.05;
  const OdriveProtocol odrive(bus, GearedMotor());
  // Node 2 (J2): half a turn at −1 turn/s at the motor.
  const Feedback reading =
      odrive.Decode(Frame(0x49, {0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x80, 0xBF}));
  ASSERT_EQ(reading.kind, Feedback::Kind::kReading);
  EXPECT_EQ(reading.joint, 1);
  EXPECT_FALSE(reading.with_torque);
  EXPECT_NEAR(reading.reading.q_rad, 0.1 - std::numbers::pi / 2, 1e-6);
  EXPECT_NEAR(reading.reading.omega_rad_s, std::numbers::pi, 1e-6);  // −(−2π)/2
  // Iq measured −2 A × 0.05 N·m/A = −0.1 N·m at the motor, +0.2 N·m at the joint.
  const Feedback torque =
      odrive.Decode(Frame(0x54, {0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x00, 0xC0}));
  ASSERT_EQ(torque.kind, Feedback::Kind::kTorque);
  EXPECT_NEAR(torque.reading.tau_nm, 0.2, 1e-7);
  const Feedback status =
      odrive.Decode(Frame(0x41, {0x00, 0x00, 0x04, 0x00, 0x01, 0x00, 0x00, 0x00}));
  ASSERT_EQ(status.kind, Feedback::Kind::kStatus);
  EXPECT_EQ(status.reading.fault_code, kOdriveAxisErrorOverTemp);
  EXPECT_EQ(odrive.FaultName(*status.reading.fault_code), "axis error 0x40000: over-temperature");
  // A sub-error flag alone names its part.
  const Feedback flagged =
      odrive.Decode(Frame(0x41, {0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x01, 0x00}));
  EXPECT_EQ(flagged.reading.fault_code, kOdriveAxisErrorEncoderFailed);
}

TEST(OdriveProtocolTest, FramesOfOtherNodesAreIgnoredAndBrokenOnesRejected) {
  const OdriveProtocol odrive(OdriveBus(), {});
  // Node 4 is not on this limb.
  EXPECT_EQ(odrive.Decode(Frame(0x89, {0, 0, 0, 0, 0, 0, 0, 0})).kind, Feedback::Kind::kIgnored);
  // The host's own command echoed, and an error report nobody asked for: not feedback.
  EXPECT_EQ(odrive.Decode(Frame(0x2C, {0, 0, 0, 0, 0, 0, 0, 0})).kind, Feedback::Kind::kIgnored);
  EXPECT_EQ(odrive.Decode(Frame(0x23, {0, 0, 0, 0, 0, 0, 0, 0})).kind, Feedback::Kind::kIgnored);
  // Short, unknown and non-finite: rejected.
  EXPECT_EQ(odrive.Decode(Frame(0x29, {0, 0, 0})).kind, Feedback::Kind::kRejected);
  EXPECT_EQ(odrive.Decode(Frame(0x25, {0, 0, 0, 0, 0, 0, 0, 0})).kind, Feedback::Kind::kRejected);
  EXPECT_EQ(odrive.Decode(Frame(0x29, {0x00, 0x00, 0xC0, 0x7F, 0, 0, 0, 0})).kind,
            Feedback::Kind::kRejected);  // a NaN position
  EXPECT_EQ(odrive.DecodeRequest(Frame(0x2C, {0, 0, 0})).kind, MotorRequest::Kind::kMalformed);
  EXPECT_EQ(odrive.DecodeRequest(Frame(0x89, {0, 0, 0, 0, 0, 0, 0, 0})).kind,
            MotorRequest::Kind::kNone);
}

TEST(OdriveProtocolTest, EmulatedReadingsAndStatusEncodeWhatTheHostDecodes) {
  const OdriveProtocol odrive(OdriveBus(), GearedMotor());
  MotorReading truth;
  truth.q_rad = 0.3;
  truth.omega_rad_s = -0.7;
  truth.tau_nm = 2.5;
  const std::vector<CanFrame> frames = odrive.EncodeReading(1, truth);
  ASSERT_EQ(frames.size(), 2u);
  const Feedback reading = odrive.Decode(frames[0]);
  const Feedback torque = odrive.Decode(frames[1]);
  EXPECT_NEAR(reading.reading.q_rad, 0.3, 1e-6);
  EXPECT_NEAR(reading.reading.omega_rad_s, -0.7, 1e-6);
  EXPECT_NEAR(torque.reading.tau_nm, 2.5, 1e-5);
  const sim2d::JointReading wire = odrive.ReadingOverTheWire(GearedMotor(), 1, {0.3, -0.7, 2.5});
  EXPECT_EQ(wire.q_rad, reading.reading.q_rad);
  EXPECT_EQ(wire.omega_rad_s, reading.reading.omega_rad_s);
  EXPECT_EQ(wire.tau_nm, torque.reading.tau_nm);
  // A healthy enabled axis is in closed loop; one at its thermistor's limit reports it, IDLE.
  MotorReading healthy;
  healthy.temperature_c = 40;
  healthy.fault_code = 0;
  EXPECT_EQ(odrive.EncodeStatus(0, healthy, true).front(),
            Frame(0x21, {0x00, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00}));
  MotorReading hot = healthy;
  hot.temperature_c = kOdriveThermistorLimit_c;
  EXPECT_EQ(odrive.EncodeStatus(0, hot, true).front(),
            Frame(0x21, {0x40, 0x00, 0x04, 0x00, 0x01, 0x01, 0x00, 0x00}));
}

TEST(OdriveProtocolTest, GarbledFramesAreCaught) {
  const OdriveProtocol odrive(OdriveBus(), {});
  std::mt19937_64 rng(7);
  MotorReading truth;
  truth.q_rad = 0.3;
  int caught = 0, changed = 0;
  for (int i = 0; i < 300; ++i) {
    CanFrame f = odrive.EncodeReading(0, truth).front();
    const CanFrame clean = f;
    odrive.Garble(&f, rng);
    if (f == clean) continue;
    ++changed;
    const Feedback fb = odrive.Decode(f);
    if (fb.kind != Feedback::Kind::kReading || std::abs(fb.reading.q_rad - 0.3) > 1e-3 ||
        std::abs(fb.reading.omega_rad_s) > 1e-3) {
      ++caught;
    }
  }
  // Cut lengths and undefined ids are always caught; a flipped bit changes a value (the limb's
  // jump filter judges those), except one in a float's lowest bits.
  EXPECT_GT(changed, 250);
  EXPECT_GT(caught, changed * 2 / 3);
}

}  // namespace
}  // namespace hw
