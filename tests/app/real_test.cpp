// gaitlab emulate and gaitlab real as two processes over UDP on 127.0.0.1: the whole path to a real
// limb. Every failure after motor mode must leave the emulator with zero velocity and then exit
// motor mode for every motor, which its own frame log shows.

#include <chrono>
#include <csignal>
#include <string>
#include <thread>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include "hw/mit_protocol.h"
#include "hw/odrive_protocol.h"
#include "hw/realtime.h"

#include "tests/app/gaitlab_process.h"
#include "tests/app/real_rig.h"
#include "tests/hw/candump_log.h"
#include "tests/hw/stop_frames.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Background;
using gaitlab_test::Emulator;
using gaitlab_test::Gaitlab;
using gaitlab_test::MotorFrames;
using gaitlab_test::Slurp;
using gaitlab_test::StartEmulator;
using gaitlab_test::TempDir;
using gaitlab_test::WaitUntil;
using hw::testing::ExpectZeroVelocityThenExit;

const fs::path kReference = fs::path(GAITLAB_SOURCE_DIR) / "assets/reference_run";

/// A copy of the reference run and an emulator (with `emulator_flags`) ready for it.
struct Rig {
  explicit Rig(const std::string& name, const std::string& emulator_flags = "")
      : dir(TempDir(name)) {
    fs::copy(kReference, dir / "run", fs::copy_options::recursive);
    emulator = StartEmulator(kReference / "config.yaml", dir, emulator_flags, dir / "emulator.log");
  }
  ~Rig() { fs::remove_all(dir); }

  /// `gaitlab real` on the emulator, in the foreground.
  gaitlab_test::Result Real(const std::string& flags) const {
    return Gaitlab("real run --bus " + emulator.LimbBus() + " --set output.figures=false " + flags,
                   dir);
  }
  /// The frames the emulated motors received, once the emulator stopped.
  std::vector<hw::CanFrame> ReceivedByTheMotors() {
    EXPECT_EQ(emulator.Stop(), 0) << Slurp(emulator.err);
    return MotorFrames(dir / "emulator.log");
  }
  nlohmann::json Summary() const {
    return nlohmann::json::parse(Slurp(dir / "run/real/summary.json"));
  }
  std::string Log() const { return Slurp(dir / "run/real/log.txt"); }

  fs::path dir;
  Emulator emulator;
};

/// The data rows of the real run's eval.csv.
long long EvalRows(const Rig& rig) {
  std::istringstream eval_csv(Slurp(rig.dir / "run/real/eval.csv"));
  long long rows = -1;  // the header
  for (std::string line; std::getline(eval_csv, line);) ++rows;
  return rows;
}

/// What every stopped real run must leave behind: exit 1, the stop in log.txt (the `error:`
/// line) and in summary.json, eval.csv of the steps run, and the stop frames at the motors.
void ExpectStoppedRun(Rig& rig, const gaitlab_test::Result& r, const std::string& cause, int joint,
                      const hw::MotorProtocol& protocol = hw::MitProtocol(hw::MotorBusConfig{},
                                                                          sim2d::MotorConfig{})) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("limb stopped (" + cause + ")"), std::string::npos) << r.err;
  const std::string log = rig.Log();
  EXPECT_NE(log.find("error: limb stopped (" + cause + ")"), std::string::npos) << log;
  const nlohmann::json summary = rig.Summary();
  ASSERT_TRUE(summary.contains("stopped")) << summary.dump(2);
  EXPECT_EQ(summary["stopped"]["cause"], cause);
  if (joint > 0) {
    EXPECT_EQ(summary["stopped"]["joint"], joint);
    EXPECT_EQ(summary["stopped"]["can_id"], joint);  // the default ids are 1, 2, 3
  } else {
    EXPECT_TRUE(summary["stopped"]["joint"].is_null());
  }
  EXPECT_NE(summary["stopped"]["message"].get<std::string>().find("limb stopped"),
            std::string::npos);
  // eval.csv holds the steps run before the stop (of the cycles it logs; none if the limb stopped
  // while homing).
  EXPECT_LE(EvalRows(rig), summary["eval_steps"].get<long long>());
  ExpectZeroVelocityThenExit(rig.ReceivedByTheMotors(), protocol);
}

/// The frames the motors received after wall-clock time `since_s`, from the emulator's log.
std::vector<hw::CanFrame> ReceivedAfter(const fs::path& can_log, double since_s) {
  std::vector<hw::CanFrame> frames;
  for (const hw::testing::CandumpLine& l : hw::testing::ReadCandumpFile(can_log).lines) {
    if (l.time_s > since_s && !l.frame.error() && l.frame.can_id() != 0) frames.push_back(l.frame);
  }
  return frames;
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

TEST(Real, PolicyCompletesACycleThroughTheEmulator) {
  Rig rig("real");
  const auto r = rig.Real("--cycles 1");
  ASSERT_EQ(r.exit_code, 0) << r.err << Slurp(rig.emulator.err);
  const auto real_summary = rig.Summary();
  EXPECT_EQ(real_summary["completion_rate"].get<double>(), 1.0);
  EXPECT_TRUE(real_summary.contains("loop_jitter_ms"));
  EXPECT_TRUE(real_summary.contains("reply_latency_ms"));
  EXPECT_FALSE(real_summary.contains("stopped"));
  EXPECT_EQ(real_summary["motor_temperature_max_c"], nlohmann::json({30, 30, 30}));
  // The same policy in simulation (the reference run's own evaluation), for the record.
  const auto sim_summary = nlohmann::json::parse(Slurp(kReference / "summary.json"));
  RecordProperty("tracking_rms_mm_emulator",
                 std::to_string(real_summary["tracking_rms_mm"].get<double>()));
  RecordProperty("tracking_rms_mm_sim",
                 std::to_string(sim_summary["tracking_rms_mm"].get<double>()));
  std::cout << "tracking rms: emulator " << real_summary["tracking_rms_mm"] << " mm, simulation "
            << sim_summary["tracking_rms_mm"] << " mm; loop jitter p99 "
            << real_summary["loop_jitter_ms"]["p99"] << " ms\n";
  // Every frame the limb sent and received is in its frame log: a command and a reply per motor
  // and step, and at the end the orderly stop, the same the motors saw.
  const std::vector<hw::CanFrame> sent = MotorFrames(rig.dir / "run/real/can.log");
  const long long steps = real_summary["eval_steps"].get<long long>();
  EXPECT_GE(static_cast<long long>(sent.size()), 3 * steps);
  ExpectZeroVelocityThenExit(sent);
  const std::vector<hw::CanFrame> received = rig.ReceivedByTheMotors();
  EXPECT_EQ(received.size(), sent.size());
  ExpectZeroVelocityThenExit(received);
  // The emulator says how far behind the wall clock it ran at worst, and under what.
  EXPECT_NE(Slurp(rig.emulator.err).find("longest lag behind the wall clock"), std::string::npos)
      << Slurp(rig.emulator.err);
}

// Issue 24: a pause of gaitlab's own (SIGSTOP for 80 ms mid-cycle, then SIGCONT) past the motors'
// watchdog of 25 ms. The emulated firmware went limp meanwhile; the old loop carried on and
// exited 0. Now it stops with that cause, sends no command after the pause (exit motor mode
// only), and summary.json says so and reports the gap.
TEST(Real, APauseOfItsOwnPastTheDrivesWatchdogStopsTheLimb) {
  Rig rig("real_sigstop");
  const fs::path real_log = rig.dir / "run/real/can.log";
  Background real(
      "real run --bus " + rig.emulator.LimbBus() + " --cycles 20 --set output.figures=false",
      rig.dir, rig.dir / "real.out", rig.dir / "real.err");
  ASSERT_TRUE(WaitUntil([&] { return rig.Log().find("homed:") != std::string::npos; }))
      << Slurp(rig.dir / "real.err");
  const std::size_t homed = MotorFrames(real_log).size();
  ASSERT_TRUE(WaitUntil([&] { return MotorFrames(real_log).size() > homed + 100; }));
  ::kill(real.pid(), SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  const double resumed_s = WallSeconds();
  ::kill(real.pid(), SIGCONT);
  EXPECT_EQ(real.Wait(), 1) << Slurp(rig.dir / "real.err");
  const std::string err = Slurp(rig.dir / "real.err");
  EXPECT_NE(err.find("limb stopped (drive watchdog)"), std::string::npos) << err;
  EXPECT_NE(err.find("the motors went limp"), std::string::npos) << err;
  const nlohmann::json summary = rig.Summary();
  EXPECT_EQ(summary["stopped"]["cause"], "drive watchdog") << summary.dump(2);
  EXPECT_GE(summary["command_gap_ms"]["max"].get<double>(), 80.0);
  EXPECT_EQ(rig.emulator.Stop(), 0);
  const std::string emulator_err = Slurp(rig.emulator.err);
  EXPECT_EQ(emulator_err.find(", 0 limp events"), std::string::npos) << emulator_err;
  // After the pause the motors got the exit frames and no command.
  const std::vector<hw::CanFrame> after = ReceivedAfter(rig.dir / "emulator.log", resumed_s);
  int exits = 0;
  for (const hw::CanFrame& f : after) {
    const std::span<const uint8_t> data(f.data.data(), 8);
    EXPECT_TRUE(hw::ClassifySpecial(data).has_value()) << "a command after the pause";
    exits += hw::ClassifySpecial(data) == hw::MitSpecial::kExitMotorMode;
  }
  EXPECT_EQ(exits, 3);
}

// Issue 1 of #24: a constant reply delay (`gaitlab emulate --delay-ms`) exited 0, every step
// finding a reply to an older command in it, and summary.json gave a latency p99 of a few ms.
// The first reply after 'enter motor mode' is matched to its frame for sure: past the stale limit
// (3 periods, 30 ms) the limb stops before it moves, and summary.json has that latency.
TEST(Real, AConstantReplyDelayStopsTheLimbBeforeItMoves) {
  for (const char* delay : {"35", "250"}) {
    SCOPED_TRACE(delay);
    Rig rig(std::string("real_delay_") + delay, std::string("--delay-ms ") + delay);
    const auto r = rig.Real("--cycles 1");
    EXPECT_NE(r.err.find("first reply came"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("a peer on the same machine"), std::string::npos) << r.err;
    const nlohmann::json summary = rig.Summary();
    for (const nlohmann::json& latency : summary["first_reply_latency_ms"]) {
      EXPECT_GE(latency.get<double>(), std::stod(delay)) << summary.dump(2);
    }
    EXPECT_EQ(summary["eval_steps"], 0);
    ExpectStoppedRun(rig, r, "stale feedback", 1);
  }
}

// Issue 1 of #24, after startup: a reply delay that creeps in mid-run (100 ms/s from 1 s after the
// first frame) kept replies coming every step and exited 0 with a latency p99 of a few ms. Each
// reply is matched to the command it answers: the limb stops with stale feedback, and
// summary.json's reply_latency_ms is that matched latency, up to the stale limit.
TEST(Real, ACreepingReplyDelayStopsTheLimbAndSummaryJsonHasItsLatency) {
  Rig rig("real_creep",
          "--set emulator.fault_after_s=1 --set emulator.fault_delay_growth_ms_per_s=100");
  const auto r = rig.Real("--cycles 20");
  EXPECT_NE(r.err.find("its newest reading answers a command sent"), std::string::npos) << r.err;
  const nlohmann::json summary = rig.Summary();
  EXPECT_GE(summary["reply_latency_ms"]["max"].get<double>(), 20.0) << summary.dump(2);
  EXPECT_LT(summary["reply_latency_ms"]["p50"].get<double>(), 10.0) << summary.dump(2);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(summary["stopped"]["cause"], "stale feedback") << summary.dump(2);
  // The three motors' replies are delayed alike: whichever was judged late first is named.
  EXPECT_TRUE(summary["stopped"]["joint"].is_number_integer()) << summary.dump(2);
  ExpectZeroVelocityThenExit(rig.ReceivedByTheMotors());
}

// A stop the user asks for (q and Enter on stdin, as STOP on the page) is a normal end: info, not
// an error, and exit 3 as `gaitlab real --help` documents; before, it read as a failure (exit 1).
TEST(Real, QOnStdinIsANormalEndWithItsOwnExitCode) {
  Rig rig("real_q");
  const fs::path fifo = rig.dir / "stdin";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int in = ::open(fifo.c_str(), O_RDWR);  // open both ends: the shell's open does not wait
  ASSERT_GE(in, 0);
  Background real(
      "real run --bus " + rig.emulator.LimbBus() + " --cycles 20 --set output.figures=false",
      rig.dir, rig.dir / "real.out", rig.dir / "real.err", fifo);
  ASSERT_TRUE(WaitUntil([&] { return rig.Log().find("homed:") != std::string::npos; }))
      << Slurp(rig.dir / "real.err");
  ASSERT_EQ(::write(in, "q\n", 2), 2);
  EXPECT_EQ(real.Wait(), 3) << Slurp(rig.dir / "real.err");
  ::close(in);
  const std::string log = rig.Log();
  EXPECT_NE(log.find("[info] stopped on request: limb stopped (stop request)"), std::string::npos)
      << log;
  EXPECT_EQ(log.find("error"), std::string::npos) << log;
  const nlohmann::json summary = rig.Summary();
  EXPECT_EQ(summary["stopped"]["cause"], "stop request");
  EXPECT_EQ(summary["stopped"]["on_request"], true);
  ExpectZeroVelocityThenExit(rig.ReceivedByTheMotors());
  const auto help = Gaitlab("real --help", rig.dir);
  EXPECT_NE(help.out.find("3 stopped on request"), std::string::npos) << help.out;
}

// real.realtime_priority puts the control loop under SCHED_FIFO where this machine allows it (as
// root), and where it does not, the run goes on and summary.json says why.
TEST(Real, RealtimePriorityPutsTheLoopUnderFifoOrSaysWhyNot) {
  std::string probe;
  std::thread([&] { probe = hw::RequestRealtimeScheduling(20, false); }).join();
  Rig rig("real_fifo");
  const auto r = rig.Real("--cycles 1 --set real.realtime_priority=20");
  ASSERT_EQ(r.exit_code, 0) << r.err << Slurp(rig.emulator.err);
  const auto summary = rig.Summary();
  EXPECT_EQ(summary["completion_rate"].get<double>(), 1.0);
  const std::string scheduling = summary["scheduling"].get<std::string>();
  if (probe.empty()) {
    EXPECT_EQ(scheduling.rfind("SCHED_FIFO 20", 0), 0u) << scheduling;
    EXPECT_NE(rig.Log().find("control loop under SCHED_FIFO 20"), std::string::npos);
  } else {
    EXPECT_NE(scheduling.find("pthread_setschedparam"), std::string::npos) << scheduling;
    EXPECT_NE(rig.Log().find("real.realtime_priority 20"), std::string::npos);
  }
  ExpectZeroVelocityThenExit(rig.ReceivedByTheMotors());
}

TEST(Real, SilentMotorStopsTheLimbAndNamesIt) {
  Rig rig("real_silent", "--silent-after 1.5 --set emulator.silent_joint=3");
  const auto r = rig.Real("--cycles 5");
  EXPECT_NE(r.err.find("CAN id 3"), std::string::npos) << r.err;
  ExpectStoppedRun(rig, r, "stale feedback", 3);
}

// A motor that heats up is warned about, then stops the limb at the temperature limit.
TEST(Real, HotMotorIsWarnedAboutThenStopsTheLimb) {
  Rig rig("real_hot",
          "--set emulator.fault_after_s=1 --set emulator.fault_joint=2 "
          "--set emulator.fault_heating_c_per_s=100");
  const auto r = rig.Real("--cycles 5");
  const std::string log = rig.Log();
  EXPECT_NE(log.find("[warning] joint J2 (CAN id 2): the motor reports"), std::string::npos) << log;
  EXPECT_NE(log.find("warning temperature of 65 °C"), std::string::npos) << log;
  ExpectStoppedRun(rig, r, "temperature", 2);
  EXPECT_GE(rig.Summary()["motor_temperature_max_c"][1].get<int>(), 80);
}

// Feedback that drifts away (a slipping encoder) stops the limb once the joint is measured past
// its soft limit, homing included; it does not run on until the homing timeout.
TEST(Real, DriftPastASoftLimitStopsTheLimb) {
  Rig rig("real_drift",
          "--set emulator.fault_after_s=0.5 --set emulator.fault_joint=1 "
          "--set emulator.fault_drift_rad_s=2");
  // Without the drift check, which would stop it first (EncoderDrift… below): the soft limit must
  // hold on its own.
  const auto r = rig.Real("--cycles 5 --set real.drift_tolerance_deg=360");
  EXPECT_NE(r.err.find("past its soft upper limit of 115.0 deg"), std::string::npos) << r.err;
  ExpectStoppedRun(rig, r, "past soft limit", 1);
}

// Issue 17 of #24: an encoder that drifts (0.5 rad/s, as fast as homing turns) moves the reading
// without the reported speed; the old limb followed such a reading until a soft limit or the
// homing timeout (20 s). It stops now within a second (CanLimbSafetyTest's drift test: homing).
TEST(Real, EncoderDriftStopsTheLimbWithinASecond) {
  Rig rig("real_encoder_drift",
          "--set emulator.fault_joint=2 --set emulator.fault_drift_rad_s=0.5");
  const auto began = std::chrono::steady_clock::now();
  const auto r = rig.Real("--cycles 1");
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  EXPECT_NE(r.err.find("a drifting or slipping encoder"), std::string::npos) << r.err;
  EXPECT_LT(took_s, 10.0);
  ExpectStoppedRun(rig, r, "encoder drift", 2);
}

// A second SIGINT while the limb holds zero velocity does not cut the stop short: exit motor mode
// still reaches every motor, after that second signal.
// The second SIGINT, sent during the stop's hold: the run ends as a stop request (exit 1) that
// counted the extra signal.
void ExpectASecondSigintLetsTheStopFinish(Rig& rig, Background& real) {
  real.Signal(SIGINT);
  EXPECT_EQ(real.Wait(), 1) << Slurp(rig.dir / "real.err");
  const std::string err = Slurp(rig.dir / "real.err");
  EXPECT_NE(err.find("limb stopped (stop request): SIGINT received"), std::string::npos) << err;
  EXPECT_NE(rig.Log().find("1 more signal(s) arrived during the stop"), std::string::npos)
      << rig.Log();
  EXPECT_EQ(rig.Summary()["stopped"]["cause"], "stop request");
}

TEST(Real, ASecondSigintDuringTheStopHoldLetsTheStopFinish) {
  Rig rig("real_sigint");
  const fs::path real_log = rig.dir / "run/real/can.log";
  Background real("real run --bus " + rig.emulator.LimbBus() +
                      " --cycles 20 --set output.figures=false --set real.stop_hold_s=1",
                  rig.dir, rig.dir / "real.out", rig.dir / "real.err");
  // Homed, and the policy has run for a while (some hundred commands more).
  ASSERT_TRUE(WaitUntil([&] { return rig.Log().find("homed:") != std::string::npos; }))
      << Slurp(rig.dir / "real.err");
  const std::size_t homed = MotorFrames(real_log).size();
  ASSERT_TRUE(WaitUntil([&] { return MotorFrames(real_log).size() > homed + 300; }));
  const std::size_t before_stop = MotorFrames(real_log).size();
  real.Signal(SIGINT);
  // The stop began: zero velocity went to the three motors; the hold (1 s) runs.
  ASSERT_TRUE(WaitUntil([&] {
    const std::vector<hw::CanFrame> frames = MotorFrames(real_log);
    return frames.size() >= before_stop + 3 &&
           std::count_if(frames.end() - 3, frames.end(), [](const hw::CanFrame& f) {
             return std::abs(hw::UnpackCommand(std::span(f.data.data(), 8), sim2d::MotorRanges{})
                                 .v_rad_s) <= hw::testing::kSpeedStep;
           }) == 3;
  })) << Slurp(rig.dir / "real.err");
  const auto second_signal = std::chrono::system_clock::now();
  ExpectASecondSigintLetsTheStopFinish(rig, real);
  // Stopped during the evaluation: eval.csv has its steps so far.
  EXPECT_GT(rig.Summary()["eval_steps"].get<long long>(), 0);
  EXPECT_GT(EvalRows(rig), 0);
  // The motors got the exit frames, and got them after the second signal: it came during the hold.
  const std::vector<hw::CanFrame> received = rig.ReceivedByTheMotors();
  ExpectZeroVelocityThenExit(received);
  const hw::testing::CandumpFile emulator_log =
      hw::testing::ReadCandumpFile(rig.dir / "emulator.log");
  const auto exit_bytes = hw::SpecialFrameBytes(hw::MitSpecial::kExitMotorMode);
  const double second_s = std::chrono::duration<double>(second_signal.time_since_epoch()).count();
  int exits = 0;
  for (const hw::testing::CandumpLine& l : emulator_log.lines) {
    if (l.frame.can_id() == 0 ||
        !std::equal(exit_bytes.begin(), exit_bytes.end(), l.frame.data.begin()))
      continue;
    ++exits;
    EXPECT_GT(l.time_s, second_s);
  }
  EXPECT_EQ(exits, 3);
}

// A policy whose network does not fit the experiment is refused before motor mode: exit 2, nothing
// sent, nothing written. The reference policy (the quick start's) was trained on 8 state values
// (velocities included) and 27 actions.
TEST(Real, MismatchedPolicyIsRefusedBeforeMotorMode) {
  Rig rig("real_mismatch");
  const auto more_state = rig.Real("--cycles 1 --set state.include_velocities=false");
  EXPECT_EQ(more_state.exit_code, 2) << more_state.err;
  EXPECT_NE(more_state.err.find("the policy's network takes 8 state values and chooses among 27 "
                                "actions, but this experiment's state has 5 values"),
            std::string::npos)
      << more_state.err;
  EXPECT_NE(more_state.err.find("nothing was sent to the limb"), std::string::npos);
  const auto more_actions =
      rig.Real("--cycles 1 --set 'actions.levels_rad_s=[-0.5, -0.25, 0, 0.25, 0.5]'");
  EXPECT_EQ(more_actions.exit_code, 2) << more_actions.err;
  EXPECT_NE(more_actions.err.find("give 125 actions"), std::string::npos) << more_actions.err;
  EXPECT_FALSE(fs::exists(rig.dir / "run/real"));
  EXPECT_TRUE(rig.ReceivedByTheMotors().empty());
}

// ---------------------------------------------------------------------------------------------
// The same limb on ODrive axes (real.protocol: odrive): the reference policy (trained on the MIT
// law) driven through ODrive's cascade at the same stiffness (vel_gain = kd, pos_gain = kp/kd, as
// experiments/motors/quickstart_odrive.yaml), which the experiment must say matches.

// The drives' keys, for the emulator and the limb alike.
const std::string kOdrive =
    "--set real.protocol=odrive --set motor.model=odrive_cascade "
    "--set 'motor.odrive_pos_gain_rad_s_per_rad=[2, 4, 15]' "
    "--set 'motor.odrive_vel_gain_nm_s_per_rad=[5, 5, 4]' "
    "--set 'motor.odrive_vel_integrator_gain_nm_per_rad=[0, 0, 0]' ";
const std::string kOdriveMatches = kOdrive + "--set real.motor_model_matches=true ";

hw::MotorBusConfig OdriveBus() {
  hw::MotorBusConfig bus;
  bus.protocol = "odrive";
  return bus;
}
const hw::OdriveProtocol kOdriveWire(OdriveBus(), sim2d::MotorConfig{});

TEST(Real, OdrivePolicyCompletesCyclesThroughTheEmulator) {
  Rig rig("real_odrive", kOdrive);
  const auto r = rig.Real("--cycles 2 " + kOdriveMatches);
  ASSERT_EQ(r.exit_code, 0) << r.err << Slurp(rig.emulator.err);
  const auto summary = rig.Summary();
  EXPECT_EQ(summary["completion_rate"].get<double>(), 1.0);
  EXPECT_FALSE(summary.contains("stopped"));
  std::cout << "ODrive: tracking rms " << summary["tracking_rms_mm"] << " mm over 2 cycles\n";
  // What the limb sent are CANSimple frames: Set_Input_Pos to nodes 1-3, and the orderly stop.
  const std::vector<hw::CanFrame> sent = MotorFrames(rig.dir / "run/real/can.log");
  int input_pos = 0;
  for (const hw::CanFrame& f : sent) {
    const hw::OdriveDecoded d = hw::DecodeOdrive(f);
    ASSERT_TRUE(d.message) << d.error;
    input_pos += std::holds_alternative<hw::OdriveSetInputPos>(*d.message);
  }
  EXPECT_GE(input_pos, 3 * summary["eval_steps"].get<long long>());
  ExpectZeroVelocityThenExit(rig.ReceivedByTheMotors(), kOdriveWire);
  EXPECT_NE(Slurp(rig.emulator.err).find("emulating three ODrive CANSimple motors"),
            std::string::npos);
}

TEST(Real, OdriveSilentDriveStopsTheLimbAndNamesIt) {
  Rig rig("real_odrive_silent", kOdrive + "--silent-after 1.5 --set emulator.silent_joint=3");
  const auto r = rig.Real("--cycles 5 " + kOdriveMatches);
  EXPECT_NE(r.err.find("CAN id 3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no reading for"), std::string::npos) << r.err;
  ExpectStoppedRun(rig, r, "stale feedback", 3, kOdriveWire);
}

// A drive error (axis error 64, MOTOR_FAILED, in the heartbeat) and a motor whose thermistor
// trips (120 °C: 30 °C + 100 °C/s × 0.9 s) stop the limb naming the fault.
TEST(Real, OdriveDriveErrorAndHotMotorStopTheLimbNamingTheFault) {
  {
    Rig rig("real_odrive_error", kOdrive +
                                     "--set emulator.fault_after_s=1 --set emulator.fault_joint=2 "
                                     "--set emulator.fault_error_code=64");
    const auto r = rig.Real("--cycles 5 " + kOdriveMatches);
    EXPECT_NE(r.err.find("error code 64: axis error 0x40: motor failed"), std::string::npos)
        << r.err;
    ExpectStoppedRun(rig, r, "motor fault", 2, kOdriveWire);
  }
  Rig rig("real_odrive_hot", kOdrive +
                                 "--set emulator.fault_after_s=1 --set emulator.fault_joint=1 "
                                 "--set emulator.fault_heating_c_per_s=100");
  const auto r = rig.Real("--cycles 5 " + kOdriveMatches);
  EXPECT_NE(r.err.find("over-temperature"), std::string::npos) << r.err;
  ExpectStoppedRun(rig, r, "motor fault", 1, kOdriveWire);
}

// SIGINT stops an ODrive limb as a MIT one, and a second SIGINT during the stop's hold lets it
// finish: Set_Axis_State IDLE reaches every axis after that second signal.
TEST(Real, OdriveSigintAndASecondOneDuringTheHoldStopTheLimb) {
  Rig rig("real_odrive_sigint", kOdrive);
  const fs::path real_log = rig.dir / "run/real/can.log";
  Background real("real run --bus " + rig.emulator.LimbBus() +
                      " --cycles 20 --set output.figures=false --set real.stop_hold_s=1 " +
                      kOdriveMatches,
                  rig.dir, rig.dir / "real.out", rig.dir / "real.err");
  ASSERT_TRUE(WaitUntil([&] { return rig.Log().find("homed:") != std::string::npos; }))
      << Slurp(rig.dir / "real.err");
  const std::size_t homed = MotorFrames(real_log).size();
  ASSERT_TRUE(WaitUntil([&] { return MotorFrames(real_log).size() > homed + 300; }));
  real.Signal(SIGINT);
  // The stop began: the last three commands sent are zero velocity; the hold (1 s) runs.
  ASSERT_TRUE(WaitUntil([&] {
    int zero = 0, commands = 0;
    const std::vector<hw::CanFrame> frames = MotorFrames(real_log);
    for (auto f = frames.rbegin(); f != frames.rend() && commands < 3; ++f) {
      const hw::MotorRequest request = kOdriveWire.DecodeRequest(*f);
      if (request.kind != hw::MotorRequest::Kind::kCommand) continue;
      ++commands;
      zero += std::abs(request.command.omega_ref_rad_s) <= hw::testing::kSpeedStep;
    }
    return frames.size() > homed + 300 && zero == 3 &&
           Slurp(rig.dir / "real.err").find("SIGINT") == std::string::npos;
  })) << Slurp(rig.dir / "real.err");
  const double second_s = WallSeconds();
  ExpectASecondSigintLetsTheStopFinish(rig, real);
  const std::vector<hw::CanFrame> received = rig.ReceivedByTheMotors();
  ExpectZeroVelocityThenExit(received, kOdriveWire);
  int idle = 0;
  for (const hw::testing::CandumpLine& l :
       hw::testing::ReadCandumpFile(rig.dir / "emulator.log").lines) {
    if (kOdriveWire.DecodeRequest(l.frame).kind != hw::MotorRequest::Kind::kDisable) continue;
    ++idle;
    EXPECT_GT(l.time_s, second_s);
  }
  EXPECT_EQ(idle, 3);
}

// A policy trained for one drive is refused on the other before anything is sent (exit 2): the
// reference policy was trained on the MIT law. Said to match, its shape is checked as on MIT.
TEST(Real, APolicyTrainedForOneDriveIsRefusedOnTheOther) {
  Rig rig("real_odrive_mismatch", kOdrive);
  const auto other = rig.Real("--cycles 1 " + kOdrive);
  EXPECT_EQ(other.exit_code, 2) << other.err;
  EXPECT_NE(other.err.find("the policy was trained for drives that speak mit (motor.model "
                           "mit_impedance)"),
            std::string::npos)
      << other.err;
  EXPECT_NE(other.err.find("this run drives odrive (motor.model odrive_cascade)"),
            std::string::npos)
      << other.err;
  EXPECT_NE(other.err.find("nothing was sent to the limb"), std::string::npos) << other.err;
  const auto shape =
      rig.Real("--cycles 1 " + kOdriveMatches + "--set state.include_velocities=false");
  EXPECT_EQ(shape.exit_code, 2) << shape.err;
  EXPECT_NE(shape.err.find("the policy's network takes 8 state values"), std::string::npos)
      << shape.err;
  EXPECT_FALSE(fs::exists(rig.dir / "run/real"));
  EXPECT_TRUE(rig.ReceivedByTheMotors().empty());
}

// The torque figure of a dry run says the emulator drove the motors, and draws or names their
// limit (the AK80-9's 18 N·m at the joint: gear ratio 1); the SVG's text is text, so it is read
// here.
TEST(Real, DryRunTorqueFigureSaysTheEmulatorRanAndNamesTheLimit) {
  const auto dir = TempDir("real_dry_figure");
  fs::copy(kReference, dir / "run", fs::copy_options::recursive);
  // About the figure, not the timing: a reply late on a loaded machine must not stop the limb.
  const auto r = Gaitlab(
      "real run --bus socketcan:can0 --dry-run --cycles 1 --set 'render.format=[svg]' "
      "--set real.stale_periods=50 --set real.drive_watchdog_s=0.5",
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = Slurp(dir / "run/real/figures/torque.svg");
  EXPECT_NE(svg.find("Motor torques: quickstart, emulator (dry run)"), std::string::npos)
      << svg.substr(0, 2000);
  EXPECT_NE(svg.find("18 N\u00B7m"), std::string::npos) << svg.substr(0, 2000);
  fs::remove_all(dir);
}

TEST(Real, DryRunPrintsCandumpLogFramesAndBadBusIsUsageError) {
  const auto dir = TempDir("real_dry");
  fs::copy(kReference, dir / "run", fs::copy_options::recursive);
  const auto r =
      Gaitlab("real run --bus socketcan:can0 --dry-run --cycles 1 --set output.figures=false", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Enter motor mode for the three motors, then MIT commands, then exit, in candump's log format.
  std::istringstream lines(r.out);
  std::vector<hw::testing::CandumpLine> printed;
  for (std::string line; std::getline(lines, line);) {
    const auto parsed = hw::testing::ParseCandumpLine(line);
    ASSERT_TRUE(parsed.has_value()) << line;
    printed.push_back(*parsed);
  }
  ASSERT_GE(printed.size(), 9u);
  EXPECT_EQ(r.out.find(") can0 001#FFFFFFFFFFFFFFFC T\n"), 18u) << r.out.substr(0, 200);
  for (const auto& l : printed) EXPECT_EQ(l.direction, hw::FrameDirection::kSent);
  EXPECT_NE(r.out.find(" can0 003#FFFFFFFFFFFFFFFC"), std::string::npos);
  EXPECT_NE(r.out.find(" can0 002#FFFFFFFFFFFFFFFD"), std::string::npos) << "exits motor mode";
  std::vector<hw::CanFrame> frames;
  for (const auto& l : printed) frames.push_back(l.frame);
  ExpectZeroVelocityThenExit(frames);
  // The run folder's frame log has the same frames and the emulated replies.
  const std::vector<hw::CanFrame> logged = MotorFrames(dir / "run/real/can.log");
  EXPECT_EQ(logged.size(), frames.size());
  const auto bad = Gaitlab("real run --bus tcp:127.0.0.1:5 --cycles 1 --out bad_out", dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("udp:LOCAL_PORT@HOST:REMOTE_PORT"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad_out")) << "a bad --bus writes nothing";
  fs::remove_all(dir);
}

}  // namespace
