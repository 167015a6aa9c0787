// The emergency stop and the stop signals (hw/emergency_stop.h, hw/stop_signal.h): a process that
// crashes in motor mode still sends zero velocity and exit motor mode, and a stop, once begun,
// is not cut short by a second signal. Crashes and kills run in a forked child; the test process
// plays the motors.

#include "hw/emergency_stop.h"

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <thread>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hw/can_limb.h"
#include "hw/can_log.h"
#include "hw/motor_emulator.h"
#include "hw/stop_signal.h"

#include "tests/hw/candump_log.h"
#include "tests/hw/rig.h"
#include "tests/hw/stop_frames.h"
#include "tests/hw/test_ports.h"

namespace hw::testing {
namespace {

namespace fs = std::filesystem;

// Waits for a child (killing it after a generous bound); returns its wait status.
int WaitForChild(pid_t pid) {
  constexpr auto kBound = std::chrono::seconds(60);
  const auto give_up = Clock::now() + kBound;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (Clock::now() > give_up) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ADD_FAILURE() << "the child hung";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status;
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<CanFrame> ReceivedByTheMotors(const MotorEmulator& emulator) {
  std::vector<CanFrame> received;
  for (const WireEvent& e : emulator.wire()) {
    if (!e.sent) received.push_back(e.frame);
  }
  return received;
}

TEST(EmergencyStopTest, FiringSendsThePreparedWritesOnce) {
  UdpPair pair = MakeUdpPair();
  const CanFrame zero = MakeFrame(1, {0x80, 0x00, 0x7F, 0xF0, 0x00, 0x33, 0x37, 0xFF});
  const CanFrame exit = MakeFrame(1, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD});
  EXPECT_FALSE(EmergencyStopArmed());
  int owner = 0;
  ArmEmergencyStop(&owner, pair.a->PrepareRawWrites(std::span(&zero, 1)), 0.0,
                   pair.a->PrepareRawWrites(std::span(&exit, 1)));
  EXPECT_TRUE(EmergencyStopArmed());
  int other = 0;
  DisarmEmergencyStop(&other);  // not its stop
  EXPECT_TRUE(EmergencyStopArmed());
  EXPECT_TRUE(FireEmergencyStop());
  EXPECT_FALSE(EmergencyStopArmed());
  EXPECT_FALSE(FireEmergencyStop());
  const auto first = pair.b->Receive(std::chrono::seconds(2));
  const auto second = pair.b->Receive(std::chrono::seconds(2));
  ASSERT_TRUE(first && second);
  EXPECT_EQ(*first, zero);
  EXPECT_EQ(*second, exit);
  EXPECT_FALSE(pair.b->Receive(std::chrono::milliseconds(20)).has_value());
  // A memory bus has no descriptor to write to: nothing to prepare.
  auto memory = MakeMemoryBusPair();
  EXPECT_TRUE(memory.first->PrepareRawWrites(std::span(&zero, 1)).empty());
}

enum class Crash { kAbort, kSegfault, kStackOverflow, kUncaughtException, kExit };

// Recurses until the stack runs out (the volatile array keeps each frame real, the volatile flag
// the compiler from seeing that it never ends).
volatile bool g_recurse = true;
int Recurse(int depth) {
  volatile char frame[1024];
  frame[0] = static_cast<char>(depth);
  if (!g_recurse) return depth;
  return Recurse(depth + 1) + frame[0];
}

void ThrowOnPurpose() {
  throw std::logic_error("nobody catches this");
}

// The child: a limb in motor mode over UDP, logging its frames, that then crashes as told.
[[noreturn]] void CrashInMotorMode(std::unique_ptr<CanBus> bus_end, const fs::path& dir,
                                   Crash crash) {
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  const int err = ::open((dir / "stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(err, STDERR_FILENO);
  InstallCrashHandlers();
  auto log = CanLog::Create(dir / "can.log", std::uint64_t{1} << 24, "can0");
  LoggingBus bus(std::move(bus_end), *log);
  CanLimbConfig config;
  config.startup_timeout_s = 10.0;  // the motors come up after the fork
  config.stop_hold_s = 0.02;
  std::atomic<bool> stop{false};
  CanLimb limb(config, LimbModel{}, bus, &stop);
  try {
    limb.Reset(ClearPose());
    for (int k = 0; k < 10; ++k) {
      limb.Command(JointVector(0.2, -0.2, 0.2));
      limb.Advance();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "the child failed before its crash: %s\n", e.what());
    std::_Exit(90);
  }
  switch (crash) {
    case Crash::kAbort:
      std::abort();  // what a failed assert does
    case Crash::kSegfault:
      std::raise(SIGSEGV);
      break;
    case Crash::kStackOverflow:
      Recurse(0);
      break;
    case Crash::kUncaughtException:
      // Here Google Test would catch it: a noexcept boundary lets it escape to std::terminate.
      []() noexcept { ThrowOnPurpose(); }();
      break;
    case Crash::kExit:
      std::exit(3);  // runs no destructor of the limb
  }
  std::_Exit(91);
}

struct CrashCase {
  const char* name;
  Crash crash;
  int signal;     // the child's end: killed by this signal, or
  int exit_code;  // exited with this code (signal 0)
};

TEST(EmergencyStopTest, ACrashInMotorModeStillSendsZeroVelocityThenExit) {
  const CrashCase cases[] = {
      {"abort", Crash::kAbort, SIGABRT, 0},
      {"segfault", Crash::kSegfault, SIGSEGV, 0},
      {"stack overflow", Crash::kStackOverflow, SIGSEGV, 0},
      {"uncaught exception", Crash::kUncaughtException, SIGABRT, 0},
      {"exit", Crash::kExit, 0, 3},
  };
  for (const CrashCase& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = fs::path(::testing::TempDir()) / ("crash_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    UdpPair pair = MakeUdpPair();
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) CrashInMotorMode(std::move(pair.a), dir, c.crash);
    pair.a.reset();
    sim2d::testing::JointPlant sim(sim2d::SimConfig{}, sim2d::LimbConfig{}, sim2d::LoadConfig{},
                                   sim2d::TerrainConfig{}, sim2d::MotorConfig{},
                                   MakeMotorProtocol(MotorBusConfig{}, sim2d::MotorConfig{}));
    sim.Reset(ClearPose());
    EmulatorConfig emulated;
    emulated.record_wire = true;
    MotorEmulator emulator(emulated, MotorBusConfig{}, sim);
    auto thread = std::make_unique<EmulatorThread>(emulator, *pair.b);
    const int status = WaitForChild(pid);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the last datagrams in flight
    thread.reset();
    const std::string err = Slurp(dir / "stderr");
    if (c.signal != 0) {
      ASSERT_TRUE(WIFSIGNALED(status)) << err;
      EXPECT_EQ(WTERMSIG(status), c.signal) << err;
    } else {
      ASSERT_TRUE(WIFEXITED(status)) << err;
      EXPECT_EQ(WEXITSTATUS(status), c.exit_code) << err;
    }
    EXPECT_NE(err.find("sent zero velocity, then exit motor mode"), std::string::npos) << err;
    EXPECT_GT(emulator.counters().commands_applied, 3u * 10);
    ExpectZeroVelocityThenExit(ReceivedByTheMotors(emulator));
    for (bool on : emulator.motor_mode()) EXPECT_FALSE(on);
    // The emergency frames are in the child's frame log too: its last lines, readable.
    const CandumpFile log = ReadCandumpFile(dir / "can.log");
    EXPECT_TRUE(log.bad.empty()) << log.bad.front();
    std::vector<CanFrame> sent;
    for (const CandumpLine& l : log.lines) {
      if (l.frame.can_id() != 0) sent.push_back(l.frame);
    }
    ExpectZeroVelocityThenExit(sent);
    fs::remove_all(dir);
  }
}

// The first stop signal only asks for a stop; while a motor is in motor mode every further one
// is counted and waits for the stop; once none is, another one ends the process the default way.
TEST(StopSignalTest, FurtherSignalsWaitForTheStopAndKillOnlyAfterIt) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    InstallStopSignalHandlers();
    ClearStopRequest();
    std::raise(SIGINT);  // no motor in motor mode, but the first signal never kills
    int limb = 0;
    ArmEmergencyStop(&limb, {}, 0.0, {});  // as a limb entering motor mode does
    std::raise(SIGINT);
    std::raise(SIGTERM);
    std::raise(SIGHUP);
    if (!StopRequested().load() || StopSignal() != SIGINT || StopSignalCount() != 4) {
      std::_Exit(10);
    }
    DisarmEmergencyStop(&limb);  // the stop is done
    std::raise(SIGINT);
    std::_Exit(11);  // not reached: that signal killed the process
  }
  const int status = WaitForChild(pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGINT);
}

}  // namespace
}  // namespace hw::testing
