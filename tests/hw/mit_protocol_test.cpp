#include "hw/mit_protocol.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace hw {
namespace {

using Bytes = std::array<uint8_t, kMitCommandLen>;

const sim2d::MotorRanges kAk = sim2d::MotorRanges{};

// Quantisation steps of the AK80-9 fields: span / (2^bits - 1).
constexpr double kStepP = 25.0 / 65535.0;
constexpr double kStepV = 100.0 / 4095.0;
constexpr double kStepKp = 500.0 / 4095.0;
constexpr double kStepKd = 5.0 / 4095.0;
constexpr double kStepT = 36.0 / 4095.0;

TEST(MitProtocolTest, DefaultModelIsAk80_9) {
  EXPECT_EQ(kAk.p_min_rad, -12.5);
  EXPECT_EQ(kAk.p_max_rad, 12.5);
  EXPECT_EQ(kAk.v_min_rad_s, -50.0);
  EXPECT_EQ(kAk.v_max_rad_s, 50.0);
  EXPECT_EQ(kAk.kp_min, 0.0);
  EXPECT_EQ(kAk.kp_max, 500.0);
  EXPECT_EQ(kAk.kd_min, 0.0);
  EXPECT_EQ(kAk.kd_max, 5.0);
  EXPECT_EQ(kAk.t_min_nm, -18.0);
  EXPECT_EQ(kAk.t_max_nm, 18.0);
  EXPECT_NO_THROW(base::Check(kAk));
}

TEST(MitProtocolTest, CheckNamesTheField) {
  sim2d::MotorRanges m;
  m.kd_max = -1.0;
  try {
    base::Check(m, "hw.motor");
    FAIL() << "expected InvalidField";
  } catch (const base::InvalidField& e) {
    EXPECT_EQ(e.key(), "hw.motor.kd_max") << e.what();
  }
  m = sim2d::MotorRanges{};
  m.p_min_rad = 13.0;  // above p_max
  EXPECT_THROW(base::Check(m), base::InvalidField);
  m = sim2d::MotorRanges{};
  m.t_min_nm = 18.0 - 1e-7;  // below t_max in double precision, equal in single
  EXPECT_THROW(base::Check(m), base::InvalidField);
}

// Hand computation: p_int = trunc((0 + 12.5)·65535/25) = trunc(32767.5) = 0x7FFF; v_int =
// trunc(50·4095/100) = 0x7FF; kp = kd = 0; t_int = trunc(18·4095/36) = 0x7FF.
TEST(MitProtocolTest, ZeroCommandPacksToTheMidScaleVector) {
  const Bytes expected{0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF};
  EXPECT_EQ(PackCommand(MitCommand{}, kAk), expected);
}

// Hand computation: p = 1 → trunc(13.5·65535/25) = trunc(35388.9) = 35388 = 0x8A3C;
// v = −10 → 40·4095/100 = 1638 = 0x666; kp = 100 → 100·4095/500 = 819 = 0x333;
// kd = 1.5 → trunc(1228.5) = 1228 = 0x4CC; τ = 2 → 20·4095/36 = 2275 = 0x8E3.
TEST(MitProtocolTest, MixedCommandPacksToTheHandComputedVector) {
  const MitCommand c{1.0, -10.0, 100.0, 1.5, 2.0};
  const Bytes expected{0x8A, 0x3C, 0x66, 0x63, 0x33, 0x4C, 0xC8, 0xE3};
  EXPECT_EQ(PackCommand(c, kAk), expected);
  const MitCommand back = UnpackCommand(expected, kAk);
  EXPECT_NEAR(back.p_rad, 35388 * 25.0 / 65535 - 12.5, 1e-5);
  EXPECT_NEAR(back.v_rad_s, -10.0, 1e-5);
  EXPECT_NEAR(back.kp, 100.0, 1e-4);
  EXPECT_NEAR(back.kd, 1228 * 5.0 / 4095, 1e-6);
  EXPECT_NEAR(back.tau_ff_nm, 2.0, 1e-5);
}

TEST(MitProtocolTest, EveryFieldClampsAtBothEdges) {
  const Bytes all_min{0, 0, 0, 0, 0, 0, 0, 0};
  const Bytes all_max{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  EXPECT_EQ(PackCommand({-12.5, -50, 0, 0, -18}, kAk), all_min);
  EXPECT_EQ(PackCommand({-1e6, -1e6, -1e6, -1e6, -1e6}, kAk), all_min);
  EXPECT_EQ(PackCommand({12.5, 50, 500, 5, 18}, kAk), all_max);
  EXPECT_EQ(PackCommand({1e6, 1e6, 1e6, 1e6, 1e6}, kAk), all_max);
  // One field at a time past its edge equals that field at its edge.
  const MitCommand mid{0.3, 2.0, 10.0, 0.5, 1.0};
  for (int field = 0; field < 5; ++field) {
    for (const double sign : {-1.0, 1.0}) {
      MitCommand past = mid;
      MitCommand edge = mid;
      double* past_f[] = {&past.p_rad, &past.v_rad_s, &past.kp, &past.kd, &past.tau_ff_nm};
      double* edge_f[] = {&edge.p_rad, &edge.v_rad_s, &edge.kp, &edge.kd, &edge.tau_ff_nm};
      const double lo[] = {-12.5, -50, 0, 0, -18};
      const double hi[] = {12.5, 50, 500, 5, 18};
      *past_f[field] = sign < 0 ? lo[field] - 7.0 : hi[field] + 7.0;
      *edge_f[field] = sign < 0 ? lo[field] : hi[field];
      EXPECT_EQ(PackCommand(past, kAk), PackCommand(edge, kAk)) << "field " << field;
    }
  }
  EXPECT_EQ(FloatToUint(-100.0, -12.5, 12.5, 16), 0u);
  EXPECT_EQ(FloatToUint(100.0, -12.5, 12.5, 16), 65535u);
  EXPECT_EQ(FloatToUint(12.5, -12.5, 12.5, 16), 65535u);
  EXPECT_EQ(FloatToUint(0.0, 0.0, 5.0, 12), 0u);
  EXPECT_EQ(FloatToUint(5.0, 0.0, 5.0, 12), 4095u);
}

// Truncation, not rounding: just below a code boundary stays on the lower code.
TEST(MitProtocolTest, FloatToUintTruncates) {
  // kd: code 1 begins at 5/4095 = 0.00122100…
  EXPECT_EQ(FloatToUint(0.00122, 0.0, 5.0, 12), 0u);
  EXPECT_EQ(FloatToUint(0.001222, 0.0, 5.0, 12), 1u);
  EXPECT_EQ(FloatToUint(2.0 * kStepKd * 0.999, 0.0, 5.0, 12), 1u);
}

TEST(MitProtocolTest, FixedPointFieldsFollowTheFirmware) {
  // The ends map to 0 and 2^bits − 1, out-of-range values clamp, NaN goes to the low end.
  EXPECT_EQ(FloatToUint(-12.5, -12.5, 12.5, 16), 0u);
  EXPECT_EQ(FloatToUint(12.5, -12.5, 12.5, 16), 65535u);
  EXPECT_EQ(FloatToUint(100.0, -12.5, 12.5, 16), 65535u);
  EXPECT_EQ(FloatToUint(-100.0, -50, 50, 12), 0u);
  EXPECT_EQ(FloatToUint(std::nan(""), -50, 50, 12), 0u);
  // Truncation, not rounding: zero on a symmetric 12-bit range lands half a step low, as on the
  // real motor (2047.5 → 2047).
  EXPECT_EQ(FloatToUint(0.0, -50, 50, 12), 2047u);
  EXPECT_NEAR(OverTheWire(0.0, -50, 50, 12), -0.5 * kStepV, 1e-5);
  // Every value comes back within one step below it.
  for (double v = -49.9; v < 49.9; v += 0.137) {
    const double back = OverTheWire(v, -50, 50, 12);
    EXPECT_LE(back, v + 1e-5);
    EXPECT_GT(back, v - kStepV - 1e-5);
  }
  // A value on the grid survives the round trip.
  EXPECT_EQ(FloatToUint(UintToFloat(1234, -18, 18, 12), -18, 18, 12), 1234u);
}

// A joint-side command in the motor's terms and back; the law's torque is the same on both sides
// of the gear (τ_joint = direction·ratio·τ_motor).
TEST(MitProtocolTest, CommandsMapBetweenJointAndMotorSides) {
  const sim2d::JointMount mount{-1, 2.5, 0.3};
  const sim2d::ImpedanceCommand c{0.4, -0.8, 60.0, 5.0, -3.0};
  const MitCommand m = MotorCommandFromJoint(mount, c);
  EXPECT_DOUBLE_EQ(m.p_rad, -2.5 * (0.4 - 0.3));
  EXPECT_DOUBLE_EQ(m.v_rad_s, -1 * 2.5 * -0.8);
  EXPECT_DOUBLE_EQ(m.kp, 60.0 / 6.25);
  EXPECT_DOUBLE_EQ(m.kd, 5.0 / 6.25);
  EXPECT_DOUBLE_EQ(m.tau_ff_nm, -1 * -3.0 / 2.5);
  const sim2d::ImpedanceCommand back = JointCommandFromMotor(mount, m);
  EXPECT_NEAR(back.p_ref_rad, c.p_ref_rad, 1e-15);
  EXPECT_NEAR(back.omega_ref_rad_s, c.omega_ref_rad_s, 1e-15);
  EXPECT_NEAR(back.kp_nm_per_rad, c.kp_nm_per_rad, 1e-12);
  EXPECT_NEAR(back.kd_nm_s_per_rad, c.kd_nm_s_per_rad, 1e-12);
  EXPECT_NEAR(back.tau_ff_nm, c.tau_ff_nm, 1e-15);
  const double q = 0.35, w = 0.2;
  const double tau_joint = c.kp_nm_per_rad * (c.p_ref_rad - q) +
                           c.kd_nm_s_per_rad * (c.omega_ref_rad_s - w) + c.tau_ff_nm;
  const double tau_motor = m.kp * (m.p_rad - sim2d::MotorPositionFromJoint(mount, q)) +
                           m.kd * (m.v_rad_s - mount.direction * mount.gear_ratio * w) +
                           m.tau_ff_nm;
  EXPECT_NEAR(mount.direction * mount.gear_ratio * tau_motor, tau_joint, 1e-12);
}

// MitProtocol is the plant's wire (sim2d::WireModel): commands and replies through the fields'
// grids, the codec's own numbers.
TEST(MitProtocolTest, ThePlantsWireIsTheCodecs) {
  sim2d::MotorConfig motor;
  const MitProtocol mit(MotorBusConfig{}, motor);
  const sim2d::WireModel& wire = mit;
  const sim2d::ImpedanceCommand c{0.123456, 0.3, 20.0, 5.0, 1.234};
  const sim2d::ImpedanceCommand sent = wire.CommandOverTheWire(motor, 1, c);
  EXPECT_NE(sent.p_ref_rad, c.p_ref_rad);
  EXPECT_NEAR(sent.p_ref_rad, c.p_ref_rad, kStepP + 1e-6);
  EXPECT_NEAR(sent.omega_ref_rad_s, c.omega_ref_rad_s, kStepV + 1e-6);
  EXPECT_NEAR(sent.kp_nm_per_rad, c.kp_nm_per_rad, kStepKp + 1e-6);
  EXPECT_NEAR(sent.kd_nm_s_per_rad, c.kd_nm_s_per_rad, kStepKd + 1e-6);
  EXPECT_NEAR(sent.tau_ff_nm, c.tau_ff_nm, kStepT + 1e-6);
  // The same values as the command frame's, decoded by the motor.
  const MotorRequest decoded = mit.DecodeRequest(mit.CommandFrame(1, c));
  ASSERT_EQ(decoded.kind, MotorRequest::Kind::kCommand);
  EXPECT_EQ(sent.p_ref_rad, decoded.command.p_ref_rad);
  EXPECT_EQ(sent.omega_ref_rad_s, decoded.command.omega_ref_rad_s);
  EXPECT_EQ(sent.kp_nm_per_rad, decoded.command.kp_nm_per_rad);
  EXPECT_EQ(sent.kd_nm_s_per_rad, decoded.command.kd_nm_s_per_rad);
  EXPECT_EQ(sent.tau_ff_nm, decoded.command.tau_ff_nm);
  // Replies: speeds arrive on the 12-bit grid the policy then sees, as the reply frame has them.
  const sim2d::JointReading r = wire.ReadingOverTheWire(motor, 0, {0.5, 0.3, 2.0});
  const double steps = (r.omega_rad_s + 50.0) / kStepV;
  EXPECT_NEAR(steps, std::round(steps), 1e-3);
  EXPECT_NE(r.omega_rad_s, 0.3);
  MotorReading truth;
  truth.q_rad = 0.5;
  truth.omega_rad_s = 0.3;
  truth.tau_nm = 2.0;
  const Feedback reply = mit.Decode(mit.EncodeReading(0, truth).front());
  ASSERT_EQ(reply.kind, Feedback::Kind::kReading);
  EXPECT_EQ(r.q_rad, reply.reading.q_rad);
  EXPECT_EQ(r.omega_rad_s, reply.reading.omega_rad_s);
  EXPECT_EQ(r.tau_nm, reply.reading.tau_nm);
  // With a reduction the joint-side grid is finer by the ratio.
  motor.gear_ratio[0] = 4.0;
  const sim2d::JointReading geared = wire.ReadingOverTheWire(motor, 0, {0.5, 0.3, 2.0});
  EXPECT_NEAR(geared.omega_rad_s, 0.3, kStepV / 4 + 1e-6);
}

TEST(MitProtocolTest, RoundTripsWithinOneQuantisationStep) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const MitCommand c{-12.5 + 25 * u(rng), -50 + 100 * u(rng), 500 * u(rng), 5 * u(rng),
                       -18 + 36 * u(rng)};
    const MitCommand b = UnpackCommand(PackCommand(c, kAk), kAk);
    // Truncation puts the decoded value at or below the original, by less than one step (plus
    // single-precision rounding).
    EXPECT_NEAR(b.p_rad, c.p_rad - kStepP / 2, kStepP / 2 + 1e-5);
    EXPECT_NEAR(b.v_rad_s, c.v_rad_s - kStepV / 2, kStepV / 2 + 1e-5);
    EXPECT_NEAR(b.kp, c.kp - kStepKp / 2, kStepKp / 2 + 1e-4);
    EXPECT_NEAR(b.kd, c.kd - kStepKd / 2, kStepKd / 2 + 1e-6);
    EXPECT_NEAR(b.tau_ff_nm, c.tau_ff_nm - kStepT / 2, kStepT / 2 + 1e-5);

    MitReply r;
    r.motor_id = static_cast<uint8_t>(1 + i % 3);
    r.p_rad = c.p_rad;
    r.v_rad_s = c.v_rad_s;
    r.tau_nm = c.tau_ff_nm;
    std::array<uint8_t, kMitLongReplyLen> buf{};
    const int len = PackReply(r, kAk, /*long_form=*/false, buf);
    ASSERT_EQ(len, kMitReplyLen);
    const auto back = UnpackReply(std::span(buf.data(), len), kAk);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->motor_id, r.motor_id);
    EXPECT_NEAR(back->p_rad, r.p_rad - kStepP / 2, kStepP / 2 + 1e-5);
    EXPECT_NEAR(back->v_rad_s, r.v_rad_s - kStepV / 2, kStepV / 2 + 1e-5);
    EXPECT_NEAR(back->tau_nm, r.tau_nm - kStepT / 2, kStepT / 2 + 1e-5);
    EXPECT_FALSE(back->temperature_c.has_value());
  }
}

// Hand computation: id 2, p 0x8A3C, v 0x666 (−10 rad/s), t 0x8E3 (2 N·m), 40 °C, no error.
TEST(MitProtocolTest, ReplyPacksAndUnpacksTheHandComputedVector) {
  const std::vector<uint8_t> wire{0x02, 0x8A, 0x3C, 0x66, 0x68, 0xE3, 0x28, 0x00};
  const auto r = UnpackReply(wire, kAk);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->motor_id, 2);
  EXPECT_NEAR(r->p_rad, 35388 * 25.0 / 65535 - 12.5, 1e-5);
  EXPECT_NEAR(r->v_rad_s, -10.0, 1e-5);
  EXPECT_NEAR(r->tau_nm, 2.0, 1e-5);
  ASSERT_TRUE(r->temperature_c.has_value());
  EXPECT_EQ(*r->temperature_c, 40);
  EXPECT_EQ(*r->error_code, 0);

  std::array<uint8_t, kMitLongReplyLen> buf{};
  ASSERT_EQ(PackReply(*r, kAk, true, buf), kMitLongReplyLen);
  EXPECT_TRUE(std::equal(buf.begin(), buf.end(), wire.begin()));

  MitReply cold = *r;
  cold.temperature_c = -5;
  cold.error_code = 3;
  PackReply(cold, kAk, true, buf);
  EXPECT_EQ(buf[6], 0xFB);
  EXPECT_EQ(buf[7], 3);
  EXPECT_EQ(*UnpackReply(buf, kAk)->temperature_c, -5);
}

TEST(MitProtocolTest, ShortRepliesAreRejected) {
  const std::vector<uint8_t> five{0x01, 0x7F, 0xFF, 0x7F, 0xF7};
  EXPECT_FALSE(UnpackReply(five, kAk).has_value());
  EXPECT_FALSE(UnpackReply({}, kAk).has_value());
}

TEST(MitProtocolTest, SpecialFramesAreTheDocumentedBytes) {
  const Bytes enter{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC};
  const Bytes exit{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD};
  const Bytes zero{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE};
  EXPECT_EQ(SpecialFrameBytes(MitSpecial::kEnterMotorMode), enter);
  EXPECT_EQ(SpecialFrameBytes(MitSpecial::kExitMotorMode), exit);
  EXPECT_EQ(SpecialFrameBytes(MitSpecial::kSetZero), zero);
  EXPECT_EQ(ClassifySpecial(enter), MitSpecial::kEnterMotorMode);
  EXPECT_EQ(ClassifySpecial(exit), MitSpecial::kExitMotorMode);
  EXPECT_EQ(ClassifySpecial(zero), MitSpecial::kSetZero);
  const Bytes all_ones{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  EXPECT_FALSE(ClassifySpecial(all_ones).has_value());
  EXPECT_FALSE(ClassifySpecial(std::span(enter.data(), 7)).has_value());
}

// Every field at full scale and the torque field at 0xFFC, 0xFFD or 0xFFE would pack into a special
// frame. τ for code c is −18 + (c + 0.5)·36/4095 (mid-code, safe from truncation edges).
TEST(MitProtocolTest, CommandsThatWouldFormASpecialFrameAreNudged) {
  for (const uint32_t code : {0xFFCu, 0xFFDu, 0xFFEu}) {
    const double tau = -18.0 + (code + 0.5) * kStepT;
    ASSERT_EQ(FloatToUint(tau, -18, 18, 12), code);
    bool nudged = false;
    const Bytes bytes = PackCommand({12.5, 50, 500, 5, tau}, kAk, &nudged);
    EXPECT_TRUE(nudged);
    EXPECT_FALSE(ClassifySpecial(bytes).has_value());
    const Bytes expected{0xFF, 0xFF, 0xFF, 0xFF,
                         0xFF, 0xFF, 0xEF, static_cast<uint8_t>(code & 0xFF)};
    EXPECT_EQ(bytes, expected);
    // Only kd moved, by one step.
    const MitCommand back = UnpackCommand(bytes, kAk);
    EXPECT_NEAR(back.kd, 5.0 - kStepKd, 1e-6);
    EXPECT_NEAR(back.tau_ff_nm, -18.0 + code * kStepT, 1e-5);
  }
  bool nudged = true;
  PackCommand({12.5, 50, 500, 5, 18}, kAk, &nudged);
  EXPECT_FALSE(nudged);
}

}  // namespace
}  // namespace hw
