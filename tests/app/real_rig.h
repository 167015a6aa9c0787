#pragma once
// Test helper for the real-limb tests: gaitlab processes in the background (`gaitlab emulate` as
// the motors, `gaitlab real` as the limb) over UDP on 127.0.0.1, waited for by what they write,
// never by a fixed sleep.

#include <chrono>
#include <csignal>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hw/can_frame.h"

#include "tests/app/gaitlab_process.h"
#include "tests/hw/candump_log.h"

extern char** environ;

namespace gaitlab_test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// A bound no healthy step comes near, even on a loaded machine: the tests wait for events, and
/// this only keeps a broken build from hanging them.
inline constexpr auto kPatience = std::chrono::seconds(60);

/// Polls `done` every 10 ms until it holds or `bound` passes; returns whether it held.
inline bool WaitUntil(const std::function<bool()>& done, Clock::duration bound = kPatience) {
  const Clock::time_point give_up = Clock::now() + bound;
  while (!done()) {
    if (Clock::now() > give_up) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

/// `gaitlab ARGS` (ARGS already shell-quoted) running in `cwd`, its stdout and stderr in files,
/// its stdin from `in`.
class Background {
 public:
  Background(const std::string& args, const fs::path& cwd, const fs::path& out, const fs::path& err,
             const fs::path& in = "/dev/null") {
    const std::string script = "cd '" + cwd.string() + "' && exec '" GAITLAB_BIN "' " + args +
                               " >'" + out.string() + "' 2>'" + err.string() + "' <'" +
                               in.string() + "'";
    const char* argv[] = {"/bin/sh", "-c", script.c_str(), nullptr};
    if (posix_spawn(&pid_, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) {
      pid_ = -1;
      ADD_FAILURE() << "cannot start " << args;
    }
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;
  ~Background() {
    if (running()) {
      Signal(SIGKILL);
      Wait();
    }
  }

  /// The gaitlab process (the shell execs it).
  pid_t pid() const { return pid_; }
  bool running() {
    if (pid_ <= 0 || status_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) status_ = status;
    return !status_;
  }
  void Signal(int signal) const {
    if (pid_ > 0 && !status_) ::kill(pid_, signal);
  }
  /// Waits for the end (killed after kPatience); returns the exit code, or 128 + the signal.
  int Wait() {
    if (!WaitUntil([this] { return !running(); })) {
      ADD_FAILURE() << "a gaitlab process hung";
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      status_ = status;
    }
    if (!status_) return -1;
    return WIFEXITED(*status_) ? WEXITSTATUS(*status_) : 128 + WTERMSIG(*status_);
  }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// `gaitlab emulate` serving the reference run's limb on free ports, every frame it receives and
/// sends in `can_log`; started once it said it is ready.
struct Emulator {
  std::unique_ptr<Background> process;
  int port = 0;       ///< the emulator's UDP port
  int peer_port = 0;  ///< the limb's
  fs::path err;       ///< its console log

  /// The limb's --bus.
  std::string LimbBus() const {
    return "udp:" + std::to_string(peer_port) + "@127.0.0.1:" + std::to_string(port);
  }
  /// Stops it (SIGINT) and waits; then its frame log is complete.
  int Stop() {
    process->Signal(SIGINT);
    return process->Wait();
  }
};

inline Emulator StartEmulator(const fs::path& experiment, const fs::path& dir,
                              const std::string& flags, const fs::path& can_log) {
  std::random_device rd;
  constexpr int kAttempts = 20;  // another test may hold a port
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    Emulator e;
    e.port = 40000 + static_cast<int>(rd() % 10000) * 2;
    e.peer_port = e.port + 1;
    e.err = dir / "emulator.err";
    e.process = std::make_unique<Background>("emulate '" + experiment.string() +
                                                 "' --bus udp:" + std::to_string(e.port) +
                                                 "@127.0.0.1:" + std::to_string(e.peer_port) +
                                                 " --can-log '" + can_log.string() + "' " + flags,
                                             dir, dir / "emulator.out", e.err);
    const bool ready = WaitUntil([&] {
      return Slurp(e.err).find("ready: emulating") != std::string::npos || !e.process->running();
    });
    if (ready && e.process->running()) return e;
    e.process->Wait();
  }
  ADD_FAILURE() << "the emulator never became ready";
  return {};
}

/// The frames the motors received (ids other than the master's 0), in order, from a frame log.
inline std::vector<hw::CanFrame> MotorFrames(const fs::path& can_log) {
  const hw::testing::CandumpFile file = hw::testing::ReadCandumpFile(can_log);
  EXPECT_TRUE(file.bad.empty()) << can_log << ": " << file.bad.front();
  std::vector<hw::CanFrame> frames;
  for (const hw::testing::CandumpLine& l : file.lines) {
    if (!l.frame.error() && l.frame.can_id() != 0) frames.push_back(l.frame);
  }
  return frames;
}

}  // namespace gaitlab_test
