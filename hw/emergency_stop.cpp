#include "hw/emergency_stop.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <mutex>

#include <sys/socket.h>
#include <unistd.h>

#include "base/demand.h"
#include "hw/can_frame.h"

namespace hw {
namespace {

struct Stage {
  std::array<RawWrite, kMaxEmergencyWrites> writes{};
  std::size_t count = 0;
};

struct Plan {
  const void* owner = nullptr;
  Stage zero_velocity;
  timespec hold{};
  Stage exit_motor_mode;
};

// Two plans, so that arming fills the one not armed and publishes it with one atomic store: a
// handler never reads a plan half written.
Plan g_plans[2];
int g_next_plan = 0;
std::atomic<Plan*> g_armed{nullptr};
static_assert(std::atomic<Plan*>::is_always_lock_free, "read from signal handlers");

std::terminate_handler g_previous_terminate = nullptr;

// Room for a handler's few frames (MINSIGSTKSZ is 2 KiB on x86-64, SIGSTKSZ 8 KiB).
constexpr std::size_t kHandlerStackBytes = 64 * 1024;

// A full socket buffer or TX queue empties within milliseconds: try a little longer than the
// firmware's 25 ms watchdog, then give up on that write.
constexpr int kWriteAttempts = 40;
constexpr long kRetryWaitNs = 1'000'000;

void Sleep(const timespec& duration) {
  timespec left = duration;
  while (nanosleep(&left, &left) != 0 && errno == EINTR) {
  }
}

void Execute(const RawWrite& w) {
  std::uint8_t bytes[RawWrite::kMaxBytes];
  std::memcpy(bytes, w.bytes.data(), w.len);
  if (w.stamp_offset >= 0) {
    timespec now{};
    clock_gettime(CLOCK_REALTIME, &now);
    constexpr std::int64_t kUsPerS = 1'000'000, kNsPerUs = 1000;
    WriteCandumpStamp(std::int64_t{now.tv_sec} * kUsPerS + now.tv_nsec / kNsPerUs,
                      reinterpret_cast<char*>(bytes) + w.stamp_offset);
  }
  for (int attempt = 0; attempt < kWriteAttempts; ++attempt) {
    const ssize_t n =
        w.address_len > 0
            ? ::sendto(w.fd, bytes, w.len, MSG_DONTWAIT | MSG_NOSIGNAL,
                       reinterpret_cast<const sockaddr*>(w.address.data()), w.address_len)
            : ::write(w.fd, bytes, w.len);
    if (n == static_cast<ssize_t>(w.len)) return;
    if (n >= 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != ENOBUFS && errno != EINTR)) {
      return;
    }
    Sleep(timespec{0, kRetryWaitNs});
  }
}

void WriteStderr(const char* text) {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

const char* SignalName(int signal) {
  switch (signal) {
    case SIGABRT:
      return "SIGABRT";
    case SIGSEGV:
      return "SIGSEGV";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGILL:
      return "SIGILL";
    case SIGTRAP:
      return "SIGTRAP";
    case SIGSYS:
      return "SIGSYS";
    case SIGQUIT:
      return "SIGQUIT";
    case SIGXCPU:
      return "SIGXCPU";
    default:
      return "a fatal signal";
  }
}

constexpr int kFatalSignals[] = {SIGABRT, SIGSEGV, SIGBUS,  SIGFPE, SIGILL,
                                 SIGTRAP, SIGSYS,  SIGQUIT, SIGXCPU};
constexpr const char* kSentStop =
    ": the motors were in motor mode; sent zero velocity, then exit "
    "motor mode\n";

extern "C" void OnFatalSignal(int signal) {
  if (FireEmergencyStop()) {
    WriteStderr("gaitlab: ");
    WriteStderr(SignalName(signal));
    WriteStderr(kSentStop);
  }
  // SA_RESETHAND restored the default action: raised again (delivered when this handler returns),
  // the signal ends the process as it would have.
  std::raise(signal);
}

[[noreturn]] void OnTerminate() {
  if (FireEmergencyStop()) {
    WriteStderr("gaitlab: std::terminate");
    WriteStderr(kSentStop);
  }
  // The previous handler says which exception escaped, then aborts.
  if (g_previous_terminate != nullptr) g_previous_terminate();
  std::abort();
}

void OnExit() {
  if (FireEmergencyStop()) {
    WriteStderr("gaitlab: exit");
    WriteStderr(kSentStop);
  }
}

void CopyStage(std::span<const RawWrite> writes, Stage* stage) {
  GAITLAB_DEMAND(writes.size() <= kMaxEmergencyWrites);
  stage->count = std::min(writes.size(), kMaxEmergencyWrites);
  std::copy_n(writes.begin(), stage->count, stage->writes.begin());
}

}  // namespace

void InstallCrashHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    g_previous_terminate = std::set_terminate(OnTerminate);
    // A stack overflow faults with no stack left to run a handler on: the handlers get their own
    // (for this thread, the control loop's).
    static std::array<std::uint8_t, kHandlerStackBytes> handler_stack;
    stack_t stack{};
    stack.ss_sp = handler_stack.data();
    stack.ss_size = handler_stack.size();
    sigaltstack(&stack, nullptr);
    struct sigaction action {};
    action.sa_handler = OnFatalSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND | SA_ONSTACK;
    for (const int signal : kFatalSignals) sigaction(signal, &action, nullptr);
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    sigaction(SIGPIPE, &ignore, nullptr);
    sigaction(SIGXFSZ, &ignore, nullptr);
    std::atexit(OnExit);
  });
}

void ArmEmergencyStop(const void* owner, std::span<const RawWrite> zero_velocity, double hold_s,
                      std::span<const RawWrite> exit_motor_mode) {
  Plan& plan = g_plans[g_next_plan];
  g_next_plan = 1 - g_next_plan;
  plan.owner = owner;
  CopyStage(zero_velocity, &plan.zero_velocity);
  CopyStage(exit_motor_mode, &plan.exit_motor_mode);
  const double whole_s = std::floor(std::max(hold_s, 0.0));
  constexpr double kNsPerS = 1e9;
  plan.hold =
      timespec{static_cast<time_t>(whole_s), static_cast<long>((hold_s - whole_s) * kNsPerS)};
  g_armed.store(&plan, std::memory_order_release);
}

void DisarmEmergencyStop(const void* owner) {
  Plan* armed = g_armed.load(std::memory_order_acquire);
  if (armed != nullptr && armed->owner == owner) g_armed.compare_exchange_strong(armed, nullptr);
}

bool EmergencyStopArmed() {
  return g_armed.load(std::memory_order_acquire) != nullptr;
}

bool FireEmergencyStop() {
  const Plan* plan = g_armed.exchange(nullptr, std::memory_order_acq_rel);
  if (plan == nullptr) return false;
  for (std::size_t i = 0; i < plan->zero_velocity.count; ++i)
    Execute(plan->zero_velocity.writes[i]);
  Sleep(plan->hold);
  for (std::size_t i = 0; i < plan->exit_motor_mode.count; ++i) {
    Execute(plan->exit_motor_mode.writes[i]);
  }
  return true;
}

}  // namespace hw
