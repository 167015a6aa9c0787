#include "hw/can_limb.h"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <functional>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "hw/emergency_stop.h"
#include "hw/motor_emulator.h"
#include "sim2d/motor.h"

#include "tests/hw/candump_log.h"
#include "tests/hw/rig.h"
#include "tests/hw/stop_frames.h"

namespace hw::testing {
namespace {

double Ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// The speed a motor actually runs at for a commanded joint speed: the command's 12-bit velocity
// field truncates (AK80-9, direct drive).
double QuantisedSpeed(double omega) {
  const sim2d::MotorRanges m;
  return OverTheWire(omega, m.v_min_rad_s, m.v_max_rad_s, kMitVelocityBits);
}

// The limb's safety tests, run against MIT, ODrive's CANSimple and the test protocol (a reply per
// command, and cyclic feedback): every stop cause holds whatever the motors speak.
class CanLimbSafetyTest : public ::testing::TestWithParam<ProtocolKind> {
 protected:
  // The emulated motors on the default bus, speaking the parameter's protocol.
  Rig MakeRig(const EmulatorConfig& config, Rig::Transport transport = Rig::Transport::kMemory,
              const MotorBusConfig& mount = {}) const {
    return Rig(config, transport, ClearPose(), kTestRealtimePriority, mount, GetParam());
  }
  std::unique_ptr<const MotorProtocol> Protocol() const { return MakeProtocol(GetParam()); }
  // Whether the parameter's drive reports on its own (the test protocol's cyclic mode, ODrive).
  bool Cyclic() const { return Protocol()->feedback_mode() == FeedbackMode::kCyclic; }
  // MIT end to end over UDP on 127.0.0.1 as on the robot; the test protocol, which proves the
  // seam and not the transport, over the in-memory pair (less exposed to a loaded machine).
  Rig::Transport EndToEnd() const {
    return GetParam() == ProtocolKind::kMit ? Rig::Transport::kUdp : Rig::Transport::kMemory;
  }
};

void ExpectInvalid(const CanLimbConfig& config, const std::string& key) {
  try {
    base::Check(config, "real");
    ADD_FAILURE() << "accepted a bad " << key;
  } catch (const base::InvalidField& e) {
    EXPECT_EQ(e.key(), key) << e.what();
  }
}

TEST(CanLimbConfigTest, DefaultsAreValidAndBadFieldsAreNamed) {
  const CanLimbConfig ok;
  EXPECT_NO_THROW(base::Check(ok));
  EXPECT_EQ(ok.stale_periods, 3);
  CanLimbConfig c = ok;
  c.bus.can_id[2] = 1;
  ExpectInvalid(c, "real.can_id[2]");
  c = ok;
  c.bus.can_id[0] = 0;  // the master id
  ExpectInvalid(c, "real.can_id[0]");
  c = ok;
  c.homing_speed_rad_s = 10.0;
  ExpectInvalid(c, "real.homing_speed_rad_s");
  c = ok;
  c.soft_lower_deg[1] = 10.0;
  ExpectInvalid(c, "real.soft_lower_deg[1]");
  c = ok;
  c.stale_periods = 0;
  ExpectInvalid(c, "real.stale_periods");
  c = ok;
  c.temperature_warn_c = 90.0;  // over the 80 °C limit: the warning would never come first
  ExpectInvalid(c, "real.temperature_warn_c");
  EmulatorConfig e;
  EXPECT_NO_THROW(base::Check(e));
  e.drop_probability = 1.5;
  EXPECT_THROW(base::Check(e), base::InvalidField);
}

// The motors are the model's (the motor section): the soft limits must map inside their position
// range and the speed clamp inside their speed range; the limb names the key.
TEST(CanLimbConfigTest, SoftLimitsAndSpeedsMustFitTheMotors) {
  auto pair = MakeMemoryBusPair();
  auto expect_rejected = [&](const CanLimbConfig& c, const LimbModel& model,
                             const std::string& key) {
    try {
      CanLimb limb(c, model, *pair.first);
      ADD_FAILURE() << "accepted a bad " << key;
    } catch (const base::InvalidField& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  };
  CanLimbConfig c;
  LimbModel model;
  model.motor.gear_ratio[0] = 9.0;
  model.motor.kd_nm_s_per_rad[0] = 5.0;
  c.soft_lower_deg[0] = -60.0;  // −9.4 rad at the motor: inside the AK80-9's ±12.5 rad
  expect_rejected(c, model, "real.soft_upper_deg[0]");  // 115° · 9 = 18.1 rad: outside
  c.soft_upper_deg[0] = 75.0;                           // 11.8 rad: inside
  EXPECT_NO_THROW(CanLimb(c, model, *pair.first));
  model.motor.gear_ratio[0] = 12.0;
  c.soft_lower_deg[0] = -50.0;
  c.soft_upper_deg[0] = 50.0;
  expect_rejected(c, model, "real.velocity_limit_rad_s");  // 5 rad/s · 12 > 50 rad/s
  LimbModel bad_motor;
  bad_motor.motor.kd_nm_s_per_rad[1] = 6.0;  // over the AK80-9's kd range of 5
  expect_rejected(CanLimbConfig{}, bad_motor, "motor.kd_nm_s_per_rad[1]");
}

TEST(CanLimbConfigTest, TheModelsControlPeriodIsThatOfARealLimb) {
  auto pair = MakeMemoryBusPair();
  LimbModel model;
  model.control_period_s = 0.0005;
  EXPECT_THROW(CanLimb(CanLimbConfig{}, model, *pair.first), std::invalid_argument);
  model.control_period_s = 0.002;
  EXPECT_NO_THROW(CanLimb(CanLimbConfig{}, model, *pair.first));
}

// A sleeping 100 Hz loop under SCHED_FIFO (on its own thread, memory not locked), when the
// container allows it. Prints the wake-up lateness for the report.
TEST(RealtimeTest, FifoSchedulingWhereAllowed) {
  EXPECT_NE(RequestRealtimeScheduling(0, false), "");  // priorities are 1-99
  std::string error;
  std::vector<double> late_s;
  std::thread loop([&] {
    error = RequestRealtimeScheduling(10, /*lock_memory=*/false);
    if (!error.empty()) return;
    constexpr auto kPeriod = std::chrono::milliseconds(10);
    Clock::time_point deadline = Clock::now();
    for (int k = 0; k < 50; ++k) {
      deadline += kPeriod;
      std::this_thread::sleep_until(deadline);
      late_s.push_back(std::chrono::duration<double>(Clock::now() - deadline).count());
    }
  });
  loop.join();
  if (!error.empty()) GTEST_SKIP() << error;
  const Percentiles p = ComputePercentiles(late_s);
  std::printf(
      "[realtime] SCHED_FIFO 10: wake-up lateness p50/p95/p99/max = %.0f/%.0f/%.0f/%.0f us\n",
      p.p50 * 1e6, p.p95 * 1e6, p.p99 * 1e6, p.max * 1e6);
  EXPECT_EQ(p.count, 50u);
}

// The control loop's timing with both ends under SCHED_FIFO (where the container allows it), for
// the report; compare the default-scheduler figures the other tests print.
TEST(RealtimeTest, ControlLoopTimingUnderFifo) {
  std::string error;
  std::thread probe([&] { error = RequestRealtimeScheduling(10, false); });
  probe.join();
  if (!error.empty()) GTEST_SKIP() << error;
  Rig rig(EmulatorConfig{}, Rig::Transport::kUdp, ClearPose(), /*realtime_priority=*/10);
  std::atomic<bool> stop{false};
  CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop);
  std::thread loop([&] {
    RequestRealtimeScheduling(10, false);
    limb.Reset(ClearPose());
    for (int k = 0; k < 100; ++k) {
      limb.Command(JointVector(0.2, -0.2, 0.2));
      limb.Advance();
    }
  });
  loop.join();
  std::printf("[realtime] udp, SCHED_FIFO both ends: %s\n", limb.TimingSummary().c_str());
  EXPECT_GE(limb.timing().jitter_s().count, 100u);
}

TEST(PercentilesTest, NearestRank) {
  std::vector<double> samples;
  for (int i = 100; i >= 1; --i) samples.push_back(i);
  const Percentiles p = ComputePercentiles(samples);
  EXPECT_EQ(p.count, 100u);
  EXPECT_EQ(p.p50, 50);
  EXPECT_EQ(p.p95, 95);
  EXPECT_EQ(p.p99, 99);
  EXPECT_EQ(p.max, 100);
  EXPECT_EQ(ComputePercentiles({}).count, 0u);
  EXPECT_EQ(ComputePercentiles({7.0}).p99, 7.0);
}

// End to end over UDP on 127.0.0.1: homing reaches the home posture, then the limb turns at the
// commanded speeds (as quantised by the protocol) through the emulated motors.
TEST(CanLimbTest, FollowsCommandedSpeedsThroughTheEmulator) {
  testing::RunRealtime([&] {
    Rig rig(EmulatorConfig{});
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop);
    const JointVector home = JointVector(35, -75, 40) * kDeg;
    limb.Reset(home);
    EXPECT_LE((limb.state().q_rad - home).cwiseAbs().maxCoeff(), 0.5 * kDeg + 1e-3);
    EXPECT_EQ(limb.state().t_s, 0.0);
    EXPECT_TRUE(limb.in_motor_mode());

    const JointVector omega(0.4, -0.4, 0.3);
    // The AK80-9's soft gains (motor section) and the hip's inertia settle the speed in about a
    // second (ζ ≈ 0.95, ω_n ≈ 3.8 rad/s at the hip): measure after that.
    constexpr int kSpinUp = 120, kMeasured = 40;
    for (int k = 0; k < kSpinUp; ++k) {
      limb.Command(omega);
      limb.Advance();
    }
    const JointVector q0 = limb.state().q_rad;
    const Clock::time_point t0 = Clock::now();
    JointVector omega_sum = JointVector::Zero();
    for (int k = 0; k < kMeasured; ++k) {
      limb.Command(omega);
      limb.Advance();
      omega_sum += limb.state().omega_rad_s;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const JointVector rate = (limb.state().q_rad - q0) / elapsed;
    const JointVector mean_omega = omega_sum / kMeasured;
    std::printf(
        "[follow] commanded %.3f %.3f %.3f rad/s; measured rate %.3f %.3f %.3f; mean "
        "reported speed %.3f %.3f %.3f\n",
        omega[0], omega[1], omega[2], rate[0], rate[1], rate[2], mean_omega[0], mean_omega[1],
        mean_omega[2]);
    for (int j = 0; j < 3; ++j) {
      const double expected = QuantisedSpeed(omega[j]);
      // The reported speed is quantised again (one more LSB); the rate over wall time also absorbs
      // emulator ticks lost to a loaded machine.
      EXPECT_NEAR(mean_omega[j], expected, 1.5 * kSpeedStep) << "joint " << j;
      EXPECT_NEAR(rate[j], expected, 0.1 * std::abs(expected) + kSpeedStep) << "joint " << j;
    }
    EXPECT_EQ(limb.counters().replies_rejected, 0u);
    EXPECT_NEAR(limb.state().t_s, (kSpinUp + kMeasured) * 0.01, 1e-9);
    // The state's endpoint is the forward kinematics of the measured angles.
    const auto p = sim2d::ForwardKinematics(sim2d::LimbConfig{}, limb.state().q_rad);
    EXPECT_NEAR((p[3] - limb.state().endpoint_W_m()).norm(), 0.0, 1e-12);
    testing::PrintTiming("follow (udp)", limb);

    // CanLimb's view equals the simulated limb's: stopped at once, the emulator has run at most a
    // couple of ticks past the last reply (0.4 rad/s for 20 ms) plus quantisation.
    rig.StopEmulator(/*drain=*/false);
    const JointVector sim_q = rig.sim.state().q_rad;
    EXPECT_LE((sim_q - limb.state().q_rad).cwiseAbs().maxCoeff(), 0.4 * 0.02 + 0.002);
  });
}

// A controller's whole reference goes to the emulated motors as it was set: the frames the
// emulator receives carry its position, speed and feed-forward torque (within a field's step) and
// the motor section's gains; a speed command afterwards is the velocity law's again.
TEST(CanLimbTest, AReferenceReachesTheEmulatedMotorsAsSent) {
  Rig rig(EmulatorConfig{}, Rig::Transport::kMemory);
  std::atomic<bool> stop{false};
  CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop);
  const sim2d::MotorConfig motor;
  const sim2d::MotorRanges& r = motor.ranges;
  testing::RunRealtime([&] {
    limb.Reset(ClearPose());
    const JointVector q = limb.state().q_rad;
    const sim2d::JointReference reference{q + JointVector(0.01, -0.01, 0.005),
                                          JointVector(0.1, -0.1, 0.05),
                                          JointVector(0.5, -0.25, 1.125)};
    limb.CommandReference(reference);
    limb.Advance();
    for (int j = 0; j < 3; ++j) {
      const sim2d::ImpedanceCommand& sent = limb.last_commands()[j];
      EXPECT_EQ(sent.p_ref_rad, reference.q_rad[j]);
      EXPECT_EQ(sent.omega_ref_rad_s, reference.omega_rad_s[j]);
      EXPECT_EQ(sent.kp_nm_per_rad, motor.kp_nm_per_rad[j]);
      EXPECT_EQ(sent.kd_nm_s_per_rad, motor.kd_nm_s_per_rad[j]);
      EXPECT_EQ(sent.tau_ff_nm, reference.tau_ff_nm[j]);
    }
    // Back to speeds: the velocity law's reference starts from the measured angles, its τ_ff is
    // the model's bias again.
    limb.Command(JointVector::Zero());
    limb.Advance();
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(limb.last_commands()[j].p_ref_rad, q[j], 0.01) << "joint " << j;
      EXPECT_NE(limb.last_commands()[j].tau_ff_nm, reference.tau_ff_nm[j]) << "joint " << j;
    }
    rig.StopEmulator();
    // Each step sends its command and polls with it again: the reference's are the third last.
    std::array<std::vector<MitCommand>, 3> received;
    for (const WireEvent& e : rig.emulator->wire()) {
      if (e.sent || e.frame.len != kMitCommandLen ||
          ClassifySpecial(std::span(e.frame.data.data(), 8)))
        continue;
      received[e.frame.can_id() - 1].push_back(
          UnpackCommand(std::span(e.frame.data.data(), 8), sim2d::MotorRanges{}));
    }
    const double p_step = (r.p_max_rad - r.p_min_rad) / ((1 << kMitPositionBits) - 1);
    const double v_step = (r.v_max_rad_s - r.v_min_rad_s) / ((1 << kMitVelocityBits) - 1);
    const double t_step = (r.t_max_nm - r.t_min_nm) / ((1 << kMitTorqueBits) - 1);
    const double kp_step = (r.kp_max - r.kp_min) / ((1 << kMitGainBits) - 1);
    const double kd_step = (r.kd_max - r.kd_min) / ((1 << kMitGainBits) - 1);
    for (int j = 0; j < 3; ++j) {
      ASSERT_GE(received[j].size(), 4u) << "joint " << j;
      const MitCommand& c = received[j][received[j].size() - 3];
      EXPECT_NEAR(c.p_rad, reference.q_rad[j], p_step) << "joint " << j;
      EXPECT_NEAR(c.v_rad_s, reference.omega_rad_s[j], v_step) << "joint " << j;
      EXPECT_NEAR(c.tau_ff_nm, reference.tau_ff_nm[j], t_step) << "joint " << j;
      EXPECT_NEAR(c.kp, motor.kp_nm_per_rad[j], kp_step) << "joint " << j;
      EXPECT_NEAR(c.kd, motor.kd_nm_s_per_rad[j], kd_step) << "joint " << j;
    }
  });
}

// Homing moves no joint faster than the cap: every command the emulator received during Reset
// has |v| ≤ homing_speed_rad_s.
TEST(CanLimbTest, HomingSpeedIsCapped) {
  Rig rig(EmulatorConfig{}, Rig::Transport::kMemory);
  std::atomic<bool> stop{false};
  CanLimbConfig config;
  config.homing_speed_rad_s = 0.8;
  CanLimb limb(config, LimbModel{}, *rig.limb_bus, &stop);
  const JointVector home = ClearPose() + JointVector(-10, 15, -10) * kDeg;
  testing::RunRealtime([&] { limb.Reset(home); });
  EXPECT_LE((limb.state().q_rad - home).cwiseAbs().maxCoeff(), 0.5 * kDeg + 1e-3);
  double fastest = 0.0;
  int commands = 0;
  for (const WireEvent& e : rig.emulator->wire()) {
    if (e.sent || e.frame.len != kMitCommandLen ||
        ClassifySpecial(std::span(e.frame.data.data(), 8)))
      continue;
    const MitCommand c = UnpackCommand(std::span(e.frame.data.data(), 8), sim2d::MotorRanges{});
    fastest = std::max(fastest, std::abs(c.v_rad_s));
    ++commands;
  }
  std::printf("[homing] %d commands, fastest %.3f rad/s (cap 0.8)\n", commands, fastest);
  EXPECT_GT(commands, 3 * 5);
  EXPECT_LE(fastest, 0.8 + kSpeedStep);
  EXPECT_GT(fastest, 0.8 - 2 * kSpeedStep);  // the 15° move saturates at the cap
}

// Holding (as --step does while it waits) keeps the motors commanded: the emulated firmware never
// goes limp and the limb stays put; time and the speed command are untouched.
TEST(CanLimbTest, HoldKeepsTheLimbUpWhileWaiting) {
  Rig rig(EmulatorConfig{}, Rig::Transport::kMemory);
  std::atomic<bool> stop{false};
  CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop);
  testing::RunRealtime([&] {
    limb.Reset(ClearPose());
    limb.Command(JointVector(0.1, 0.1, 0.1));
    limb.Advance();
    const JointVector held_at = limb.state().q_rad;
    const double t_s = limb.state().t_s;
    std::atomic<bool> release{false};
    std::thread enter([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(150));  // someone presses Enter
      release.store(true);
    });
    limb.HoldUntil(release);
    enter.join();
    EXPECT_LE((limb.state().q_rad - held_at).cwiseAbs().maxCoeff(), 1.0 * kDeg);
    EXPECT_EQ(limb.state().t_s, t_s);
    EXPECT_GE(limb.counters().steps, 10u);
    EXPECT_EQ(rig.emulator->counters().limp_events, 0u);
  });
}

// The lifecycle is one named state: unconfigured until Start, enabled through the startup checks
// and the homing move, running once homed, stopped after Shutdown (a stop's stopping state lies
// inside Stop). Homing again passes through enabled.
TEST_P(CanLimbSafetyTest, TheLifecycleRunsThroughItsNamedStates) {
  Rig rig = MakeRig(EmulatorConfig{});
  std::atomic<bool> stop{false};
  CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, Protocol());
  EXPECT_EQ(limb.lifecycle(), LimbLifecycle::kUnconfigured);
  EXPECT_FALSE(limb.in_motor_mode());
  EXPECT_TRUE(rig.emulator->wire().empty());
  limb.Start();
  EXPECT_EQ(limb.lifecycle(), LimbLifecycle::kEnabled);
  EXPECT_TRUE(limb.in_motor_mode());
  EXPECT_TRUE(EmergencyStopArmed());
  limb.Reset(ClearPose());
  EXPECT_EQ(limb.lifecycle(), LimbLifecycle::kRunning);
  limb.Command(JointVector(0.1, 0.0, 0.0));
  limb.Advance();
  limb.Reset(ClearPose());  // homes back, through enabled, and runs again
  EXPECT_EQ(limb.lifecycle(), LimbLifecycle::kRunning);
  limb.Shutdown();
  EXPECT_EQ(limb.lifecycle(), LimbLifecycle::kStopped);
  EXPECT_FALSE(limb.in_motor_mode());
  EXPECT_FALSE(EmergencyStopArmed());
  limb.Start();  // a limb once stopped does not start again
  EXPECT_EQ(limb.lifecycle(), LimbLifecycle::kStopped);
  EXPECT_STREQ(ToString(LimbLifecycle::kStopping), "stopping");
  rig.StopEmulator();
  for (bool on : rig.emulator->motor_mode()) EXPECT_FALSE(on);
}

TEST_P(CanLimbSafetyTest, SilentMotorAtStartupIsNamed) {
  MotorBusConfig emulated;
  emulated.can_id[1] = 9;  // nothing answers as CAN id 2
  Rig rig = MakeRig(EmulatorConfig{}, Rig::Transport::kMemory, emulated);
  std::atomic<bool> stop{false};
  CanLimbConfig config;
  config.startup_timeout_s = 0.1;
  CanLimb limb(config, LimbModel{}, *rig.limb_bus, &stop, Protocol());
  try {
    limb.Reset(ClearPose());
    FAIL() << "expected LimbStopped";
  } catch (const LimbStopped& e) {
    EXPECT_EQ(e.cause(), StopCause::kSilentMotor);
    EXPECT_EQ(e.joint(), 1);
    const std::string what = e.what();
    EXPECT_NE(what.find("joint J2 (CAN id 2)"), std::string::npos) << what;
    EXPECT_NE(what.find("enter motor mode"), std::string::npos) << what;
  }
  EXPECT_FALSE(limb.in_motor_mode());
}

// A drive powered up late hears none of the first 'enter motor mode' frames. One that replies per
// frame answers a resent one (its reply timed from that); a cyclic drive begins its readings with
// it, which startup took for a link that delays every reading by the wait and stopped the limb
// (stale feedback, "first reply came 300 ms after"). It has a declared wait,
// real.cyclic_start_timeout_s, and past it a message that names it.
TEST_P(CanLimbSafetyTest, ADriveThatComesUpLateStartsWithinItsWait) {
  EmulatorConfig emulated;
  emulated.powered_after_s = 0.3;
  Rig rig = MakeRig(emulated);
  std::atomic<bool> stop{false};
  CanLimbConfig config;
  config.startup_timeout_s = 0.6;  // for MIT and the per-frame protocol (the default is 0.5 s)
  CanLimb limb(config, LimbModel{}, *rig.limb_bus, &stop, Protocol());
  testing::RunRealtime([&] {
    limb.Reset(ClearPose());
    for (int k = 0; k < 20; ++k) {
      limb.Command(JointVector(0.1, -0.1, 0.1));
      limb.Advance();
    }
  });
  EXPECT_EQ(limb.lifecycle(), LimbLifecycle::kRunning);
  for (const std::optional<double>& latency : limb.first_reply_latency_s()) {
    ASSERT_TRUE(latency.has_value());
    EXPECT_LT(*latency, 0.010);  // from the enable it heard
  }
  limb.Shutdown();
  rig.StopEmulator();
  EXPECT_GT(rig.emulator->counters().unpowered, 3u * 10);  // it missed 30 enables
}

TEST_P(CanLimbSafetyTest, ADriveThatNeverComesUpIsNamedWithItsWait) {
  const bool cyclic = Cyclic();
  EmulatorConfig emulated;
  emulated.powered_after_s = 100.0;
  Rig rig = MakeRig(emulated);
  std::atomic<bool> stop{false};
  CanLimbConfig config;
  config.startup_timeout_s = 0.2;
  config.cyclic_start_timeout_s = 0.3;
  CanLimb limb(config, LimbModel{}, *rig.limb_bus, &stop, Protocol());
  const Clock::time_point start = Clock::now();
  try {
    limb.Start();
    FAIL() << "expected LimbStopped";
  } catch (const LimbStopped& e) {
    EXPECT_EQ(e.cause(), StopCause::kSilentMotor) << e.what();
    EXPECT_EQ(e.joint(), 0) << e.what();
    const std::string what = e.what();
    std::printf("[never up] %s\n", what.c_str());
    EXPECT_NE(what.find(cyclic ? "within 0.30 s of 'enter motor mode' (real.cyclic_start_timeout_s)"
                               : "within 0.20 s (real.startup_timeout_s)"),
              std::string::npos)
        << what;
  }
  EXPECT_GE(Ms(Clock::now() - start), cyclic ? 300.0 : 200.0);
  EXPECT_FALSE(limb.in_motor_mode());
}

TEST_P(CanLimbSafetyTest, StartupRefusesAJointOutsideItsSoftLimits) {
  Rig rig = MakeRig(EmulatorConfig{});
  std::atomic<bool> stop{false};
  CanLimbConfig config;
  config.soft_upper_deg[2] = 20.0;  // the limb stands at 45°
  CanLimb limb(config, LimbModel{}, *rig.limb_bus, &stop, Protocol());
  try {
    limb.Start();
    FAIL() << "expected LimbStopped";
  } catch (const LimbStopped& e) {
    EXPECT_EQ(e.cause(), StopCause::kOutOfLimits);
    EXPECT_EQ(e.joint(), 2);
    EXPECT_NE(std::string(e.what()).find("joint J3 (CAN id 3)"), std::string::npos) << e.what();
  }
  // Nothing moved: the only commands on the wire are the stop's zero-velocity frames.
  int commands = 0;
  for (const WireEvent& e : rig.emulator->wire()) {
    const MotorRequest request = rig.emulator->protocol().DecodeRequest(e.frame);
    if (e.sent || request.kind != MotorRequest::Kind::kCommand) continue;
    EXPECT_NEAR(request.command.omega_ref_rad_s, 0.0, kSpeedStep);
    ++commands;
  }
  EXPECT_EQ(commands, 3);
  // A home posture outside the soft limits is refused before any I/O.
  CanLimb other(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, Protocol());
  EXPECT_THROW(other.Reset(JointVector(0, 10 * kDeg, 0)), std::runtime_error);
}

// The emulator's motor 2 falls silent mid-run: the limb stops within three control periods of the
// first unanswered command and the error names joint J2 and CAN id 2.
TEST(CanLimbFaultTest, SilentEmulatorStopsTheLimbWithinThreePeriods) {
  testing::RunRealtime([&] {
    EmulatorConfig emulated;
    emulated.silent_after_s = 0.4;
    emulated.silent_joint = 2;
    Rig rig(emulated);
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop);
    Clock::time_point caught{};
    try {
      limb.Reset(ClearPose());
      for (int k = 0; k < 200; ++k) {
        limb.Command(JointVector(0.1, -0.1, 0.1));
        limb.Advance();
      }
      FAIL() << "expected LimbStopped";
    } catch (const LimbStopped& e) {
      caught = Clock::now();
      EXPECT_EQ(e.cause(), StopCause::kStaleFeedback);
      EXPECT_EQ(e.joint(), 1);
      const std::string what = e.what();
      EXPECT_NE(what.find("joint J2 (CAN id 2)"), std::string::npos) << what;
      EXPECT_NE(what.find("sent zero velocity and exit motor mode"), std::string::npos) << what;
      std::printf("[silent] %s\n", what.c_str());
    }
    rig.StopEmulator();
    // The first command to motor 2 that went unanswered: the first one received after its last
    // reply.
    const std::vector<WireEvent> wire = rig.emulator->wire();
    Clock::time_point last_reply{};
    for (const WireEvent& e : wire) {
      if (e.sent && e.frame.data[0] == 2) last_reply = e.time;
    }
    Clock::time_point first_unanswered{};
    for (const WireEvent& e : wire) {
      if (!e.sent && e.frame.can_id() == 2 && e.time > last_reply) {
        first_unanswered = e.time;
        break;
      }
    }
    ASSERT_NE(first_unanswered, Clock::time_point{});
    // Commands to motor 2 (J2 was told −0.1 rad/s) that went unanswered before the stop's own
    // zero-velocity and exit frames: three steps, or four when the last reply came in late, during
    // the next step, and so counted for it; each step sends its command twice (the command, then
    // the poll poll_lead_s before the deadline).
    const int frames_per_step = CanLimbConfig{}.poll_lead_s > 0 ? 2 : 1;
    int unanswered = 0;
    for (const WireEvent& e : wire) {
      if (e.sent || e.frame.can_id() != 2 || e.time <= last_reply) continue;
      const std::span<const uint8_t> data(e.frame.data.data(), 8);
      if (!ClassifySpecial(data) &&
          UnpackCommand(data, sim2d::MotorRanges{}).v_rad_s < -kSpeedStep) {
        ++unanswered;
      }
    }
    std::printf("[silent] %d commands to J2 unanswered before the stop\n", unanswered);
    EXPECT_GE(unanswered, 3 * frames_per_step);
    EXPECT_LE(unanswered, 4 * frames_per_step);
    const double stop_ms = Ms(caught - first_unanswered);
    const double detect_ms = stop_ms - CanLimbConfig{}.stop_hold_s * 1000.0;
    std::printf(
        "[silent] last reply -> stop: %.1f ms; first unanswered command -> stop: %.1f ms "
        "(of which %.0f ms zero-velocity hold) -> detection after %.1f ms = %.2f periods\n",
        Ms(caught - last_reply), stop_ms, CanLimbConfig{}.stop_hold_s * 1000.0, detect_ms,
        detect_ms / 10.0);
    // Three periods after the first unanswered command (never sooner), plus the scheduler's delay
    // on a loaded machine (the jitter printed below).
    EXPECT_GE(detect_ms, 30.0 - 3.0);
    EXPECT_LE(detect_ms, 40.0 + 20.0);
    testing::PrintTiming("silent (udp)", limb);
  });
}

// Dropped and garbled frames are counted and survived.
TEST(CanLimbFaultTest, DroppedAndGarbledFramesAreCountedAndSurvived) {
  testing::RunRealtime([&] {
    EmulatorConfig emulated;
    emulated.drop_probability = 0.04;
    emulated.garble_probability = 0.04;
    emulated.seed = 5;
    Rig rig(emulated);
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop);
    limb.Reset(ClearPose());
    const JointVector start = limb.state().q_rad;
    constexpr int kSteps = 150;
    const JointVector omega(0.2, -0.2, 0.2);
    for (int k = 0; k < kSteps; ++k) {
      limb.Command(omega);
      limb.Advance();
    }
    const JointVector moved = limb.state().q_rad - start;
    limb.Shutdown();
    rig.StopEmulator();
    const EmulatorCounters e = rig.emulator->counters();
    const CanLimbCounters& c = limb.counters();
    std::printf(
        "[faults] emulator: %llu received, %llu dropped, %llu garbled, %llu replies; limb: "
        "%llu replies, %llu rejected, %llu missed over %llu steps\n",
        (unsigned long long)e.frames_received, (unsigned long long)e.dropped,
        (unsigned long long)e.garbled, (unsigned long long)e.replies_sent,
        (unsigned long long)c.replies, (unsigned long long)c.replies_rejected,
        (unsigned long long)c.replies_missed, (unsigned long long)c.steps);
    EXPECT_GT(e.dropped, 0u);
    EXPECT_GT(e.garbled, 0u);
    EXPECT_GT(c.replies_rejected, 0u);
    EXPECT_LE(c.replies_rejected, e.garbled);  // only garbled replies can be rejected
    // A step goes unanswered only when a frame was lost (the poll answers for a dropped command).
    EXPECT_LE(c.replies_missed, e.dropped + e.garbled);
    EXPECT_LE(c.replies + c.replies_rejected, e.replies_sent);
    // And the limb still moved as told.
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(moved[j], QuantisedSpeed(omega[j]) * kSteps * 0.01, 0.3 * kSteps * 0.01 * 0.2)
          << "joint " << j;
    }
    testing::PrintTiming("faults (udp)", limb);
  });
}

// Delayed replies (less than a period) are survived, and the latency the limb measures is the
// delay the emulator adds.
TEST(CanLimbFaultTest, DelayedRepliesShowInTheMeasuredLatency) {
  testing::RunRealtime([&] {
    EmulatorConfig emulated;
    emulated.delay_ms = 4.0;
    Rig rig(emulated);
    std::atomic<bool> stop{false};
    // Without the poll: its replies (4 ms after a poll 1.5 ms before the deadline) would land in
    // the next step and be timed from that step's command.
    CanLimbConfig config;
    config.poll_lead_s = 0.0;
    CanLimb limb(config, LimbModel{}, *rig.limb_bus, &stop);
    limb.Reset(ClearPose());
    for (int k = 0; k < 50; ++k) {
      limb.Command(JointVector(0.1, 0.1, -0.1));
      limb.Advance();
    }
    const Percentiles latency = limb.timing().latency_s();
    testing::PrintTiming("delay 4 ms (udp)", limb);
    // Under SCHED_FIFO each reply arrives within its own step; under a loaded default scheduler a
    // late wake-up can pair a reply with the next command, so only the median is checked.
    EXPECT_GE(latency.p50, 0.004);
    EXPECT_LE(latency.p50, 0.004 + 0.003);
  });
}

// Near a soft limit the command into the limit is cut back; away from it passes.
TEST_P(CanLimbSafetyTest, CommandsIntoASoftLimitAreSuppressed) {
  testing::RunRealtime([&] {
    Rig rig = MakeRig(EmulatorConfig{}, EndToEnd());
    std::atomic<bool> stop{false};
    CanLimbConfig config;
    config.soft_upper_deg[0] = 50.0;  // J1 homes to 45°, 5° below it
    CanLimb limb(config, LimbModel{}, *rig.limb_bus, &stop, Protocol());
    limb.Reset(ClearPose());
    double highest = -1e9;
    for (int k = 0; k < 60; ++k) {  // 0.6 s at 1 rad/s would carry J1 34° past the limit
      const double q_before = limb.state().q_rad[0];
      limb.Command(JointVector(1.0, 0.0, 0.0));
      limb.Advance();
      // The speed sent reaches the limit in one step at most.
      EXPECT_LE(limb.safe_omega_rad_s()[0], std::max(0.0, (50 * kDeg - q_before) / 0.01) + 1e-9);
      highest = std::max(highest, limb.state().q_rad[0]);
    }
    std::printf("[limit] J1 highest %.2f deg (soft limit 50), %llu suppressed steps\n",
                highest / kDeg, (unsigned long long)limb.counters().limit_suppressions[0]);
    EXPECT_GT(limb.counters().limit_suppressions[0], 10u);
    EXPECT_EQ(limb.counters().limit_suppressions[1], 0u);
    // The limb coasts at most a little past the limit: one step of motion and the servo's lag.
    EXPECT_LE(highest, 50 * kDeg + 1.5 * kDeg);
    EXPECT_GT(highest, 48 * kDeg);
    // Away from the limit is allowed.
    const double at_limit = limb.state().q_rad[0];
    for (int k = 0; k < 20; ++k) {
      limb.Command(JointVector(-0.5, 0.0, 0.0));
      limb.Advance();
    }
    EXPECT_LT(limb.state().q_rad[0], at_limit - 0.05);
  });
}

// Checks that after `since` the emulator received, for every motor, a zero-velocity command and
// then "exit motor mode", and nothing after the exit.
void ExpectZeroVelocityThenExit(const MotorEmulator& emulator, Clock::time_point since) {
  std::vector<CanFrame> received;
  for (const WireEvent& e : emulator.wire()) {
    if (!e.sent && e.time >= since) received.push_back(e.frame);
  }
  testing::ExpectZeroVelocityThenExit(received, emulator.protocol());
}

// ODrive: a drive whose heartbeat stops while its readings still come (the emulated one sends one
// heartbeat, then none for 10 s) stops the limb after stale_periods heartbeat periods (3 × 100 ms),
// naming it; one that falls silent altogether is stale after 3 of its reading periods, the
// heartbeat's loss not waited for.
MotorBusConfig OdriveBusWithHeartbeat(double heartbeat_rate_ms) {
  MotorBusConfig bus;
  bus.protocol = "odrive";
  bus.odrive_heartbeat_rate_ms = heartbeat_rate_ms;
  return bus;
}

LimbStopped RunOdriveUntilStopped(Rig& rig, Clock::time_point* stopped) {
  std::atomic<bool> stop{false};
  CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, rig.LimbProtocol());
  try {
    testing::RunRealtime([&] {
      limb.Reset(ClearPose());
      for (int k = 0; k < 300; ++k) {
        limb.Command(JointVector(0.1, -0.1, 0.1));
        limb.Advance();
      }
    });
  } catch (const LimbStopped& e) {
    *stopped = Clock::now();
    return e;
  }
  ADD_FAILURE() << "the limb did not stop";
  return LimbStopped(StopCause::kStopRequest, -1, "did not stop");
}

TEST(CanLimbOdriveTest, ADriveWhoseHeartbeatStopsStopsTheLimb) {
  Rig rig(EmulatorConfig{}, Rig::Transport::kMemory, ClearPose(), kTestRealtimePriority,
          OdriveBusWithHeartbeat(10000.0), ProtocolKind::kOdrive);
  const Clock::time_point began = Clock::now();
  Clock::time_point stopped{};
  const LimbStopped stop = RunOdriveUntilStopped(rig, &stopped);
  const std::string what = stop.what();
  EXPECT_EQ(stop.cause(), StopCause::kHeartbeatLost) << what;
  EXPECT_NE(what.find("its last heartbeat came"), std::string::npos) << what;
  EXPECT_NE(what.find("limit 3 heartbeats of 100.0 ms"), std::string::npos) << what;
  EXPECT_NE(what.find("sent zero velocity and exit motor mode"), std::string::npos) << what;
  const double after_ms = Ms(stopped - began);
  EXPECT_GE(after_ms, 300.0);
  EXPECT_LE(after_ms, 600.0);
  rig.StopEmulator();
  ExpectZeroVelocityThenExit(*rig.emulator, began);
}

TEST(CanLimbOdriveTest, ASilentDriveIsStaleByItsReadingsAge) {
  EmulatorConfig emulated;
  emulated.silent_after_s = 0.4;
  emulated.silent_joint = 3;
  Rig rig(emulated, Rig::Transport::kMemory, ClearPose(), kTestRealtimePriority,
          OdriveBusWithHeartbeat(100.0), ProtocolKind::kOdrive);
  const Clock::time_point began = Clock::now();
  Clock::time_point stopped{};
  const LimbStopped stop = RunOdriveUntilStopped(rig, &stopped);
  const std::string what = stop.what();
  EXPECT_EQ(stop.cause(), StopCause::kStaleFeedback) << what;
  EXPECT_EQ(stop.joint(), 2);
  EXPECT_NE(what.find("no reading for"), std::string::npos) << what;
  EXPECT_NE(what.find("limit 3 periods of 10.0 ms"), std::string::npos) << what;
  // Silent from 0.4 s after the first frame: stale 30 ms later, well before a lost heartbeat
  // (300 ms) would be.
  EXPECT_LE(Ms(stopped - began), 400.0 + 200.0);
  rig.StopEmulator();
  ExpectZeroVelocityThenExit(*rig.emulator, began);
}

// A stop request ends the run with zero velocity and exit motor mode on the wire before return.
TEST_P(CanLimbSafetyTest, StopRequestSendsZeroVelocityAndExitBeforeReturning) {
  testing::RunRealtime([&] {
    Rig rig = MakeRig(EmulatorConfig{}, EndToEnd());
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, Protocol());
    limb.Reset(ClearPose());
    Clock::time_point requested{}, returned{};
    try {
      for (int k = 0; k < 500; ++k) {
        limb.Command(JointVector(0.5, -0.5, 0.5));
        limb.Advance();
        if (k == 20) {
          requested = Clock::now();
          stop.store(true);
        }
      }
      FAIL() << "expected LimbStopped";
    } catch (const LimbStopped& e) {
      returned = Clock::now();
      EXPECT_EQ(e.cause(), StopCause::kStopRequest);
      EXPECT_EQ(e.joint(), -1);
    }
    EXPECT_FALSE(limb.in_motor_mode());
    EXPECT_EQ(limb.lifecycle(), LimbLifecycle::kStopped);
    rig.StopEmulator();
    ExpectZeroVelocityThenExit(*rig.emulator, requested);
    Clock::time_point last_exit{};
    for (const WireEvent& e : rig.emulator->wire()) {
      if (!e.sent &&
          rig.emulator->protocol().DecodeRequest(e.frame).kind == MotorRequest::Kind::kDisable)
        last_exit = e.time;
    }
    std::printf(
        "[stop] request -> return %.1f ms; the last exit frame reached the emulator %.3f ms "
        "%s return\n",
        Ms(returned - requested), std::abs(Ms(last_exit - returned)),
        last_exit <= returned ? "before" : "after");
    // The frames were sent before the throw (UDP delivery to the other thread may finish just
    // after).
    EXPECT_LE(Ms(last_exit - returned), 5.0);
    EXPECT_LE(Ms(returned - requested), 10.0 + 10.0 + 10.0);  // finish the step, hold, exit
    const auto modes = rig.emulator->motor_mode();
    for (bool on : modes) EXPECT_FALSE(on);
  });
}

// SIGTERM through the installed handler does the same.
TEST_P(CanLimbSafetyTest, SigtermStopsTheLimb) {
  Rig rig = MakeRig(EmulatorConfig{});
  ClearStopRequest();
  InstallStopSignalHandlers();
  // The global, signal-driven flag.
  CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &StopRequested(), Protocol());
  limb.Reset(ClearPose());
  const Clock::time_point raised = Clock::now();
  try {
    for (int k = 0; k < 500; ++k) {
      limb.Command(JointVector(0.2, 0.0, 0.0));
      limb.Advance();
      if (k == 5) std::raise(SIGTERM);
    }
    FAIL() << "expected LimbStopped";
  } catch (const LimbStopped& e) {
    EXPECT_EQ(e.cause(), StopCause::kStopRequest);
    EXPECT_NE(std::string(e.what()).find("SIGTERM"), std::string::npos) << e.what();
  }
  EXPECT_EQ(StopSignal(), SIGTERM);
  ClearStopRequest();
  std::signal(SIGTERM, SIG_DFL);
  rig.StopEmulator();
  ExpectZeroVelocityThenExit(*rig.emulator, raised);
}

// A limb against motors with `emulated`'s faults, over the in-memory bus.
struct FaultRig {
  FaultRig(const EmulatorConfig& emulated, ProtocolKind protocol,
           const CanLimbConfig& config = CanLimbConfig{})
      : rig(emulated, Rig::Transport::kMemory, ClearPose(), kTestRealtimePriority, {}, protocol),
        limb(config, LimbModel{}, *rig.limb_bus, &stop, rig.LimbProtocol()) {}

  // Homes to `home` and runs at `omega` (at most `steps` steps) until the limb stops; checks that
  // the stop came and that zero velocity, then exit motor mode, reached every motor. The loop
  // runs under SCHED_FIFO where allowed: a pause of a loaded machine's default scheduler past the
  // drives' watchdog would stop it for that instead.
  LimbStopped RunUntilStopped(const JointVector& home, const JointVector& omega, int steps) {
    const Clock::time_point began = Clock::now();
    try {
      testing::RunRealtime([&] {
        limb.Reset(home);
        for (int k = 0; k < steps; ++k) {
          limb.Command(omega);
          limb.Advance();
        }
      });
    } catch (const LimbStopped& e) {
      rig.StopEmulator();
      ExpectZeroVelocityThenExit(*rig.emulator, began);
      return e;
    }
    ADD_FAILURE() << "the limb did not stop";
    return LimbStopped(StopCause::kStopRequest, -1, "did not stop");
  }

  Rig rig;
  std::atomic<bool> stop{false};
  CanLimb limb;
};

// Every error code of the AK driver stops the limb, naming the code's meaning and the motor.
TEST_P(CanLimbSafetyTest, MotorErrorCodesStopTheLimbNamingTheFault) {
  EmulatorConfig emulated;
  emulated.fault_after_s = 0.3;
  emulated.fault_joint = 2;
  emulated.fault_error_code = 2;
  FaultRig f(emulated, GetParam());
  const LimbStopped stop = f.RunUntilStopped(ClearPose(), JointVector(0.1, 0.1, 0.1), 200);
  EXPECT_EQ(stop.cause(), StopCause::kMotorFault);
  EXPECT_EQ(stop.joint(), 1);
  const std::string what = stop.what();
  EXPECT_NE(what.find("error code 2: " + f.limb.protocol().FaultName(2)), std::string::npos)
      << what;
  EXPECT_NE(what.find("J2 (CAN id 2)"), std::string::npos) << what;
}

TEST(MitProtocolFaultTest, AkErrorCodesAreNamed) {
  EXPECT_STREQ(DescribeMotorError(2), "over-current");
  EXPECT_STREQ(DescribeMotorError(1), "over-temperature");
  EXPECT_STREQ(DescribeMotorError(5), "encoder fault");
  EXPECT_NE(std::string(DescribeMotorError(77)).find("does not define"), std::string::npos);
}

// A motor that heats up is warned about once, at the warning temperature, and stops the limb at
// the limit.
TEST_P(CanLimbSafetyTest, AHotMotorIsWarnedAboutThenStopsTheLimb) {
  EmulatorConfig emulated;
  emulated.fault_after_s = 0.2;
  emulated.fault_joint = 3;
  emulated.fault_heating_c_per_s = 150.0;  // 30 °C, then 65 °C after 0.23 s, 80 °C after 0.33 s
  FaultRig f(emulated, GetParam());
  std::vector<std::string> warnings;
  f.limb.SetWarningSink([&](const std::string& w) { warnings.push_back(w); });
  const LimbStopped stop = f.RunUntilStopped(ClearPose(), JointVector(0.1, 0.1, 0.1), 300);
  if (GetParam() == ProtocolKind::kOdrive) {
    // CANSimple reports no temperature: the drive's thermistor disarms the axis at 120 °C (0.6 s
    // in) and its heartbeat names the over-temperature.
    EXPECT_EQ(stop.cause(), StopCause::kMotorFault) << stop.what();
    EXPECT_EQ(stop.joint(), 2);
    EXPECT_NE(std::string(stop.what()).find("over-temperature"), std::string::npos) << stop.what();
    EXPECT_TRUE(warnings.empty());
    return;
  }
  EXPECT_EQ(stop.cause(), StopCause::kTemperature) << stop.what();
  EXPECT_EQ(stop.joint(), 2);
  EXPECT_NE(std::string(stop.what()).find("temperature limit of 80 °C"), std::string::npos)
      << stop.what();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("J3 (CAN id 3)"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("warning temperature of 65 °C"), std::string::npos) << warnings[0];
  EXPECT_EQ(f.limb.counters().warnings, 1u);
  EXPECT_GE(f.limb.max_temperatures_c()[2].value_or(0), 80);
  EXPECT_EQ(f.limb.max_temperatures_c()[0], 30);
}

// A reading below the sensor's range (−128 °C: a broken sensor) stops the limb too.
TEST_P(CanLimbSafetyTest, AnImpossibleTemperatureStopsTheLimb) {
  if (GetParam() == ProtocolKind::kOdrive) GTEST_SKIP() << "CANSimple reports no temperature";
  EmulatorConfig emulated;
  emulated.fault_after_s = 0.2;
  emulated.fault_joint = 1;
  emulated.fault_heating_c_per_s = -1000.0;
  FaultRig f(emulated, GetParam());
  const LimbStopped stop = f.RunUntilStopped(ClearPose(), JointVector::Zero(), 200);
  EXPECT_EQ(stop.cause(), StopCause::kTemperature);
  EXPECT_EQ(stop.joint(), 0);
  EXPECT_NE(std::string(stop.what()).find("sensor fault"), std::string::npos) << stop.what();
}

// Feedback that drifts past a soft limit stops the limb, homing included: suppressing the
// commands into the limit is not enough when the measurement itself runs away.
TEST_P(CanLimbSafetyTest, AJointMeasuredPastItsSoftLimitStopsTheLimbEvenWhileHoming) {
  EmulatorConfig emulated;
  emulated.fault_joint = 1;
  emulated.fault_drift_rad_s = 2.0;  // faster than homing (0.5 rad/s) can follow
  // The drift check (ADriftingEncoderStopsTheLimbWhileHoming…) would stop it first: this test is
  // about the soft limit, which must hold on its own.
  CanLimbConfig config;
  config.drift_tolerance_deg = 360.0;
  FaultRig f(emulated, GetParam(), config);
  const Clock::time_point began = Clock::now();
  const LimbStopped stop =
      f.RunUntilStopped(ClearPose() + JointVector(-10, 0, 0) * kDeg, JointVector::Zero(), 1);
  const std::string what = stop.what();
  EXPECT_EQ(stop.cause(), StopCause::kSoftLimit) << what;
  EXPECT_EQ(stop.joint(), 0);
  EXPECT_NE(what.find("past its soft upper limit of 115.0 deg by more than 3.0 deg while homing"),
            std::string::npos)
      << what;
  // Stopped within a step or two of the tolerance, not at the homing timeout.
  EXPECT_LE(f.limb.state().q_rad[0], (115.0 + 3.0) * kDeg + 2.5 * 0.01 + 1e-9);
  EXPECT_LT(Clock::now() - began, std::chrono::seconds(5));
}

// A reply that implies a joint turning faster than the limb can (velocity limit + margin) is
// dropped as garbled, although the protocol's ±50 rad/s range would allow it: replies that keep
// doing so leave the limb without feedback, and it stops. How many of the stale periods held a
// rejected reading and how many none depends on when the emulator got the CPU (a cyclic drive's
// readings come on its own clock), so the test asks that readings were rejected, not how many.
TEST_P(CanLimbSafetyTest, RepliesFasterThanTheLimbCanTurnAreDropped) {
  EmulatorConfig emulated;
  emulated.fault_after_s = 0.3;
  emulated.fault_joint = 2;
  emulated.fault_drift_rad_s = 20.0;  // over 5 + 5 rad/s, well under 50 rad/s
  // The drift check would stop it on the first readings past the onset that the jump filter
  // lets by: this test is about the filter.
  CanLimbConfig config;
  config.drift_tolerance_deg = 360.0;
  FaultRig f(emulated, GetParam(), config);
  const LimbStopped stop = f.RunUntilStopped(ClearPose(), JointVector::Zero(), 200);
  EXPECT_EQ(stop.cause(), StopCause::kStaleFeedback) << stop.what();
  EXPECT_EQ(stop.joint(), 1);
  EXPECT_GE(f.limb.counters().replies_rejected, 1u);
  // The message says what to check.
  EXPECT_NE(std::string(stop.what()).find("a peer on the same machine"), std::string::npos)
      << stop.what();
  EXPECT_NE(std::string(stop.what()).find("real.stale_periods"), std::string::npos) << stop.what();
}

// Issue 17 of #24: an encoder that drifts as fast as homing moves (0.5 rad/s) keeps the reported
// angle where it was while the true joint runs away; on the old limb it ran until the homing
// timeout (20 s). The reported angle no longer agrees with the reported speed: stopped within
// a fraction of a second, the true joint a few degrees from where it started.
TEST_P(CanLimbSafetyTest, ADriftingEncoderStopsTheLimbWhileHomingLongBeforeTheTimeout) {
  EmulatorConfig emulated;
  emulated.fault_joint = 1;
  emulated.fault_drift_rad_s = 0.5;
  FaultRig f(emulated, GetParam());
  const Clock::time_point began = Clock::now();
  // Home lies 10° below: homing turns J1 down at its cap while the reading drifts up as fast.
  const LimbStopped stop =
      f.RunUntilStopped(ClearPose() + JointVector(-10, 0, 0) * kDeg, JointVector::Zero(), 1);
  const double took_s = std::chrono::duration<double>(Clock::now() - began).count();
  const double true_moved_deg = std::abs(f.rig.sim.state().q_rad[0] - ClearPose()[0]) / kDeg;
  std::printf("[drift] %s\n[drift] stopped after %.2f s; the true J1 moved %.1f deg\n", stop.what(),
              took_s, true_moved_deg);
  EXPECT_EQ(stop.cause(), StopCause::kEncoderDrift) << stop.what();
  EXPECT_EQ(stop.joint(), 0);
  EXPECT_NE(std::string(stop.what()).find("while homing"), std::string::npos) << stop.what();
  EXPECT_LT(took_s, 2.0);
  EXPECT_LT(true_moved_deg, 10.0);
}

// A pause of the loop's own (a loaded machine, SIGSTOP) past the drives' watchdog: the motors
// went limp meanwhile (the emulated firmware counts it), so the limb stops with that cause,
// commands nothing more (the disable frames only) and reports the gap; before the fix the loop
// carried on commanding as if nothing happened.
TEST_P(CanLimbSafetyTest, APauseOfTheLoopPastTheDrivesWatchdogStopsTheLimbUncommanded) {
  Rig rig = MakeRig(EmulatorConfig{});
  std::atomic<bool> stop{false};
  CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, Protocol());
  Clock::time_point resumed{};
  try {
    // Under SCHED_FIFO where allowed: no pause but the test's own.
    testing::RunRealtime([&] {
      limb.Reset(ClearPose());
      for (int k = 0; k < 20; ++k) {
        limb.Command(JointVector(0.1, -0.1, 0.1));
        limb.Advance();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(80));
      resumed = Clock::now();
      for (int k = 0; k < 20; ++k) {
        limb.Command(JointVector(0.1, -0.1, 0.1));
        limb.Advance();
      }
    });
    FAIL() << "expected LimbStopped";
  } catch (const LimbStopped& e) {
    EXPECT_EQ(e.cause(), StopCause::kDriveWatchdog) << e.what();
    EXPECT_NE(std::string(e.what()).find("the motors went limp"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sent exit motor mode only"), std::string::npos)
        << e.what();
    std::printf("[watchdog] %s\n", e.what());
  }
  EXPECT_FALSE(limb.in_motor_mode());
  const Percentiles gap = limb.timing().command_gap_s();
  std::printf("[watchdog] command gap p50/p99/max %.1f/%.1f/%.1f ms\n", gap.p50 * 1e3,
              gap.p99 * 1e3, gap.max * 1e3);
  EXPECT_GE(gap.max, 0.080);
  rig.StopEmulator();
  EXPECT_GE(rig.emulator->counters().limp_events, 1u);
  // After the pause no command reached a motor: only the disable frames.
  int commands = 0, disables = 0;
  for (const WireEvent& e : rig.emulator->wire()) {
    if (e.sent || e.time < resumed) continue;
    const MotorRequest request = rig.emulator->protocol().DecodeRequest(e.frame);
    commands += request.kind == MotorRequest::Kind::kCommand;
    disables += request.kind == MotorRequest::Kind::kDisable;
  }
  EXPECT_EQ(commands, 0);
  EXPECT_EQ(disables, 3);
  for (bool on : rig.emulator->motor_mode()) EXPECT_FALSE(on);
}

// Issue 1 of #24: a link that delays every reply by the same time. Each step still finds some
// reply in it (to an older frame), so counting unanswered steps never stopped the limb. The
// first reply after 'enter motor mode' answers that frame for sure: its latency is the link's,
// and past the stale limit the limb stops before it moves.
// A cyclic drive's readings answer no frame, and one powered up late begins them with the first
// enable it heard, not the first sent (ACyclicDriveThatComesUpLateStarts): its link's delay shows
// at startup only up to a control period, so only the latency under the limit is checked there.
TEST_P(CanLimbSafetyTest, AConstantReplyDelayStopsTheLimbBeforeItMoves) {
  const bool cyclic = Cyclic();
  for (const double delay_ms : cyclic ? std::vector<double>{} : std::vector{35.0, 100.0, 250.0}) {
    SCOPED_TRACE(delay_ms);
    EmulatorConfig emulated;
    emulated.delay_ms = delay_ms;
    Rig rig = MakeRig(emulated);
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, Protocol());
    try {
      limb.Reset(ClearPose());
      for (int k = 0; k < 100; ++k) {
        limb.Command(JointVector(0.1, -0.1, 0.1));
        limb.Advance();
      }
      ADD_FAILURE() << "expected LimbStopped";
    } catch (const LimbStopped& e) {
      EXPECT_EQ(e.cause(), StopCause::kStaleFeedback) << e.what();
      EXPECT_NE(std::string(e.what()).find("first reply came"), std::string::npos) << e.what();
      std::printf("[delay %.0f ms] %s\n", delay_ms, e.what());
    }
    for (const std::optional<double>& latency : limb.first_reply_latency_s()) {
      ASSERT_TRUE(latency.has_value());
      EXPECT_GE(*latency, delay_ms / 1000.0);
    }
    EXPECT_EQ(limb.counters().steps, 0u);  // nothing was commanded
  }
  // Under the stale limit the run goes on, and the latency is the delay's.
  EmulatorConfig emulated;
  emulated.delay_ms = 4.0;
  Rig rig = MakeRig(emulated);
  std::atomic<bool> stop{false};
  CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, Protocol());
  limb.Start();
  for (const std::optional<double>& latency : limb.first_reply_latency_s()) {
    ASSERT_TRUE(latency.has_value());
    // A cyclic reading timed from the last enable before it can be one resent after the enable
    // it answers (a loaded machine delayed the first reading past a period).
    EXPECT_GE(*latency, cyclic ? 0.0 : 0.004);
    EXPECT_LE(*latency, 0.004 + (cyclic ? 0.010 : 0.030));
  }
  limb.Shutdown();
}

// Issue 1 of #24, after startup: a delay that creeps in mid-run, by ~1 ms per step (far below the
// stale limit per step), keeps replies coming every step, to ever older commands: counting steps
// without a reply never fired, and the latency ("first reply after each command") stayed small.
// Each reply is matched to the command it answers: the limb stops once the newest reading answers
// a command stale_periods steps old, and the latency it records is the delay's. A cyclic drive's
// readings answer no command (nothing to match): not tested there.
TEST_P(CanLimbSafetyTest, ACreepingReplyDelayStopsTheLimbOnceTheFeedbackIsStale) {
  if (Cyclic()) GTEST_SKIP() << "cyclic readings answer no command";
  testing::RunRealtime([&] {
    EmulatorConfig emulated;
    emulated.fault_after_s = 1.0;  // 1 s of cycles without delay, then 100 ms/s
    emulated.fault_delay_growth_ms_per_s = 100.0;
    Rig rig = MakeRig(emulated, EndToEnd());
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, Protocol());
    limb.Reset(ClearPose());
    const Clock::time_point start = Clock::now();
    try {
      for (int k = 0; k < 300; ++k) {
        limb.Command(JointVector(0.1, -0.1, 0.1));
        limb.Advance();
      }
      ADD_FAILURE() << "expected LimbStopped";
    } catch (const LimbStopped& e) {
      EXPECT_EQ(e.cause(), StopCause::kStaleFeedback) << e.what();
      EXPECT_NE(std::string(e.what()).find("answers a command sent"), std::string::npos)
          << e.what();
      std::printf("[creeping delay] %s\n", e.what());
    }
    const double stopped_s = std::chrono::duration<double>(Clock::now() - start).count();
    const Percentiles latency = limb.timing().latency_s();
    std::printf("[creeping delay] stopped %.2f s into the cycles; latency p50/max %.1f/%.1f ms\n",
                stopped_s, latency.p50 * 1e3, latency.max * 1e3);
    // Not before the delay began, and well before it reached 100 ms: the stale limit is 30 ms.
    EXPECT_GT(stopped_s, 1.0);
    EXPECT_LT(stopped_s, 1.0 + 0.8);
    // The latency recorded is the delay's, up to the limit; the first second's is the link's.
    EXPECT_GE(latency.max, 0.020);
    EXPECT_LT(latency.p50, 0.005);
    rig.StopEmulator();
    EXPECT_GT(rig.emulator->counters().replies_sent, 3u * 200);  // replies kept coming
  });
}

// A delay that creeps up and stays under the stale limit runs on, and the latency follows it.
TEST_P(CanLimbSafetyTest, ACreepingDelayUnderTheStaleLimitRunsOn) {
  if (Cyclic()) GTEST_SKIP() << "cyclic readings answer no command";
  testing::RunRealtime([&] {
    EmulatorConfig emulated;
    emulated.fault_after_s = 0.2;
    emulated.fault_delay_growth_ms_per_s = 12.0;  // 0.12 ms per step, 14 ms after 1.2 s
    Rig rig = MakeRig(emulated, EndToEnd());
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, *rig.limb_bus, &stop, Protocol());
    limb.Reset(ClearPose());
    for (int k = 0; k < 120; ++k) {
      limb.Command(JointVector(0.1, -0.1, 0.1));
      limb.Advance();
    }
    const Percentiles latency = limb.timing().latency_s();
    std::printf("[creeping delay, under the limit] latency p50/max %.1f/%.1f ms\n",
                latency.p50 * 1e3, latency.max * 1e3);
    // The delay is 6 ms at the median step: main's "first reply after each command" read 0.1 ms.
    EXPECT_GE(latency.p50, 0.003);
    EXPECT_GE(latency.max, 0.010);
    limb.Shutdown();
  });
}

// A bus decorator that injects a frame (an error frame, a garbled reply) or fails a write on
// request.
class FaultyBus final : public CanBus {
 public:
  explicit FaultyBus(CanBus& inner) : inner_(inner) {}
  bool Send(const CanFrame& frame) override { return SendBatch(std::span(&frame, 1)); }
  bool SendBatch(std::span<const CanFrame> frames) override {
    if (fail_next_send) {
      fail_next_send = false;
      ++counters_.send_failures;
      error_ = "injected: No buffer space available";
      return false;
    }
    return inner_.SendBatch(frames);
  }
  std::optional<CanFrame> Receive(std::chrono::nanoseconds timeout) override {
    if (inject) {
      CanFrame f = *std::exchange(inject, std::nullopt);
      if (f.error()) state_ = NextBusState(state_, f);
      return f;
    }
    return inner_.Receive(timeout);
  }
  BusState state() const override { return state_; }
  const BusCounters& counters() const override { return counters_; }
  const std::string& last_error() const override { return error_; }
  const std::string& name() const override { return inner_.name(); }

  bool fail_next_send = false;
  std::optional<CanFrame> inject;

 private:
  CanBus& inner_;
  BusState state_ = BusState::kErrorActive;
  BusCounters counters_;
  std::string error_;
};

// Item 14 of #24: a garbled first reply (386.6 deg on J1) read as "outside its soft limits … move
// it inside by hand": no hand puts a joint past its mechanical range. Beyond it the message says
// what the reading is (a garbled reply, a wrong zero, another motor) and that nothing moved; a
// joint really outside its soft limits but inside that range keeps the advice to move it.
TEST_P(CanLimbSafetyTest, AFirstReadingNoPostureGivesIsNotAskedToBeMovedByHand) {
  // The message of the stop that J1's first reading at `reading_deg` gives (it must stop, out of
  // limits, on J1).
  const auto stop_message = [&](double reading_deg) -> std::string {
    Rig rig = MakeRig(EmulatorConfig{});
    FaultyBus bus(*rig.limb_bus);
    MotorReading first;
    first.q_rad = reading_deg * kDeg;
    first.temperature_c = 30;
    first.fault_code = 0;
    bus.inject = rig.LimbProtocol()->EncodeReading(0, first).front();
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, bus, &stop, Protocol());
    try {
      limb.Start();
    } catch (const LimbStopped& e) {
      EXPECT_EQ(e.cause(), StopCause::kOutOfLimits) << e.what();
      EXPECT_EQ(e.joint(), 0) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "expected LimbStopped";
    return "";
  };
  for (const double reading_deg :
       {386.6, -200.0, 121.0 + CanLimbConfig{}.soft_limit_tolerance_deg}) {
    SCOPED_TRACE(reading_deg);
    const std::string what = stop_message(reading_deg);
    EXPECT_NE(what.find("beyond the joint's mechanical range [-90.0, 120.0] deg"),
              std::string::npos)
        << what;
    EXPECT_EQ(what.find("by hand"), std::string::npos) << what;
  }
  // Outside the soft limits (115°) but inside the range: moved there by hand, moved back by hand.
  const std::string what = stop_message(118.0);
  EXPECT_NE(what.find("move it inside by hand"), std::string::npos) << what;
}

struct BusFault {
  const char* name;
  StopCause cause;
  std::function<void(FaultyBus&)> apply;
};

TEST_P(CanLimbSafetyTest, ErrorFramesBusOffAndFailedWritesStopTheLimb) {
  CanFrame crtl;
  crtl.id = kCanErrFlag | kCanErrCrtl;
  crtl.len = 8;
  crtl.data[1] = kCanErrCrtlRxPassive;
  CanFrame busoff;
  busoff.id = kCanErrFlag | kCanErrBusOff;
  busoff.len = 8;
  const BusFault faults[] = {
      {"error frame", StopCause::kErrorFrame, [&](FaultyBus& b) { b.inject = crtl; }},
      {"bus-off", StopCause::kBusOff, [&](FaultyBus& b) { b.inject = busoff; }},
      {"failed write", StopCause::kWriteFailed, [](FaultyBus& b) { b.fail_next_send = true; }},
  };
  for (const BusFault& fault : faults) {
    SCOPED_TRACE(fault.name);
    Rig rig = MakeRig(EmulatorConfig{});
    FaultyBus bus(*rig.limb_bus);
    std::atomic<bool> stop{false};
    CanLimb limb(CanLimbConfig{}, LimbModel{}, bus, &stop, Protocol());
    limb.Reset(ClearPose());
    Clock::time_point injected{};
    try {
      for (int k = 0; k < 100; ++k) {
        if (k == 10) {
          injected = Clock::now();
          fault.apply(bus);
        }
        limb.Command(JointVector(0.2, 0.2, -0.2));
        limb.Advance();
      }
      FAIL() << "expected LimbStopped";
    } catch (const LimbStopped& e) {
      EXPECT_EQ(e.cause(), fault.cause) << e.what();
      std::printf("[bus fault] %s\n", e.what());
    }
    EXPECT_EQ(limb.counters().steps, limb.counters().steps);  // reached
    EXPECT_LE(limb.counters().steps, 60u + 11u);              // stopped at once (homing + 10)
    rig.StopEmulator();
    ExpectZeroVelocityThenExit(*rig.emulator, injected);
    // After a stop the limb stays stopped.
    EXPECT_THROW(limb.Advance(), LimbStopped);
  }
}

// Dry run: the frames CanLimb sends, logged in candump's log format, while it drives the emulated
// limb.
TEST(CanLimbTest, DryRunLogsTheFramesCanLimbSends) {
  sim2d::testing::JointPlant sim(sim2d::SimConfig{}, sim2d::LimbConfig{}, sim2d::LoadConfig{},
                                 sim2d::TerrainConfig{}, sim2d::MotorConfig{},
                                 MakeMotorProtocol(MotorBusConfig{}, sim2d::MotorConfig{}));
  sim.Reset(ClearPose());
  const std::filesystem::path path = std::filesystem::path(::testing::TempDir()) / "dry_run.log";
  std::atomic<bool> stop{false};
  const JointVector home = ClearPose() + JointVector(5, -5, 5) * kDeg;
  {
    auto out = CanLog::Create(path, std::uint64_t{1} << 24, "can0");
    DryRunBus bus(EmulatorConfig{}, MotorBusConfig{}, sim, *out);
    CanLimb limb(CanLimbConfig{}, LimbModel{}, bus, &stop);
    testing::RunRealtime([&] {
      limb.Reset(home);
      limb.Command(JointVector::Zero());
      limb.Advance();
    });
    // The emulated limb really moved home.
    EXPECT_LE((limb.state().q_rad - home).cwiseAbs().maxCoeff(), 0.5 * kDeg + 1e-3);
    EXPECT_GT(bus.emulator().counters().commands_applied, 3u * 5);
  }
  const CandumpFile file = ReadCandumpFile(path);
  EXPECT_TRUE(file.bad.empty()) << file.bad.front();
  const std::vector<CandumpLine>& all = file.lines;
  ASSERT_GE(all.size(), 3u + 3u + 3u + 3u);
  const auto enter = SpecialFrameBytes(MitSpecial::kEnterMotorMode);
  const auto exit = SpecialFrameBytes(MitSpecial::kExitMotorMode);
  for (uint32_t j = 0; j < 3; ++j) {
    EXPECT_EQ(all[j].frame.can_id(), j + 1);
    EXPECT_TRUE(std::equal(enter.begin(), enter.end(), all[j].frame.data.begin()));
  }
  // The destructor left motor mode; only the frames sent are logged (no replies to id 0).
  EXPECT_EQ(all.back().frame.can_id(), 3u);
  EXPECT_TRUE(std::equal(exit.begin(), exit.end(), all.back().frame.data.begin()));
  for (const CandumpLine& l : all) {
    EXPECT_EQ(l.interface_name, "can0");
    EXPECT_NE(l.frame.can_id(), 0u);
  }
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Protocols, CanLimbSafetyTest,
                         ::testing::Values(ProtocolKind::kMit, ProtocolKind::kTestReplies,
                                           ProtocolKind::kTestCyclic, ProtocolKind::kOdrive),
                         [](const ::testing::TestParamInfo<ProtocolKind>& info) {
                           return std::string(ToString(info.param));
                         });

}  // namespace
}  // namespace hw::testing
