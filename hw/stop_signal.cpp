#include "hw/stop_signal.h"

#include <csignal>

#include "hw/emergency_stop.h"

namespace hw {
namespace {

std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};
std::atomic<int> g_stop_signals{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the stop flag is written from a signal handler");

constexpr int kStopSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGUSR1, SIGUSR2, SIGALRM};

extern "C" void OnStopSignal(int signal) {
  const int count = g_stop_signals.fetch_add(1, std::memory_order_relaxed) + 1;
  int none = 0;
  g_stop_signal.compare_exchange_strong(none, signal, std::memory_order_relaxed);
  g_stop_requested.store(true, std::memory_order_release);
  if (count >= 2 && !EmergencyStopArmed()) {
    // The limb is out of motor mode: a second signal ends the program the default way (it is
    // delivered again when this handler returns).
    struct sigaction action {};
    action.sa_handler = SIG_DFL;
    sigemptyset(&action.sa_mask);
    sigaction(signal, &action, nullptr);
    std::raise(signal);
  }
}

}  // namespace

std::atomic<bool>& StopRequested() {
  return g_stop_requested;
}

void InstallStopSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  // Every stop signal is blocked while one is handled, so the count is exact.
  for (const int signal : kStopSignals) sigaddset(&action.sa_mask, signal);
  // No SA_RESTART: a blocking wait returns EINTR and the loop sees the flag at once. No
  // SA_RESETHAND: a second signal during the stop must not kill the process before the motors
  // left motor mode.
  action.sa_flags = 0;
  for (const int signal : kStopSignals) sigaction(signal, &action, nullptr);
}

int StopSignal() {
  return g_stop_signal.load(std::memory_order_relaxed);
}

int StopSignalCount() {
  return g_stop_signals.load(std::memory_order_relaxed);
}

void ClearStopRequest() {
  g_stop_signals.store(0);
  g_stop_signal.store(0);
  g_stop_requested.store(false);
}

}  // namespace hw
