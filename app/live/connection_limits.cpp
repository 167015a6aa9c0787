#include "app/live/connection_limits.h"

#include <algorithm>
#include <cerrno>
#include <functional>
#include <memory>

#include <dlfcn.h>
#include <poll.h>
#include <sys/socket.h>

namespace app::live {
namespace {

using Clock = std::chrono::steady_clock;

// The connection the calling thread serves; `active` only on the pool's threads, while they do.
struct Budget {
  bool active = false;
  std::size_t bytes_left = 0;
  Clock::time_point deadline{};
};
thread_local Budget t_budget;

// Milliseconds to the deadline, at least 0, rounded up (a poll of 0 ms would spin).
int MillisecondsLeft() {
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(t_budget.deadline - Clock::now());
  return static_cast<int>(std::max<std::chrono::milliseconds::rep>(left.count(), 0));
}

class LimitedPool : public httplib::TaskQueue {
 public:
  LimitedPool(std::size_t threads, ConnectionLimits limits) : pool_(threads), limits_(limits) {}

  void enqueue(std::function<void()> serve) override {
    pool_.enqueue([this, serve = std::move(serve)] {
      t_budget = {true, limits_.max_request_bytes, Clock::now() + limits_.request_timeout};
      serve();
      t_budget = {};
    });
  }
  void shutdown() override { pool_.shutdown(); }

 private:
  httplib::ThreadPool pool_;
  ConnectionLimits limits_;
};

template <class Function>
Function* Next(const char* name) {
  return reinterpret_cast<Function*>(::dlsym(RTLD_NEXT, name));
}

}  // namespace

httplib::TaskQueue* NewLimitedPool(std::size_t threads, ConnectionLimits limits) {
  return new LimitedPool(threads, limits);
}

}  // namespace app::live

using app::live::Clock;
using app::live::t_budget;

// httplib's reads, bounded on the pool's threads (connection_limits.h). The process's own
// definitions come before libc's for every library it loads, httplib's included.
extern "C" ssize_t recv(int fd, void* buffer, size_t length, int flags) {
  static auto* const next = app::live::Next<ssize_t(int, void*, size_t, int)>("recv");
  if (t_budget.active) {
    if (t_budget.bytes_left == 0 || Clock::now() >= t_budget.deadline) {
      errno = ECONNRESET;
      return -1;
    }
    length = std::min(length, t_budget.bytes_left);
  }
  const ssize_t n = next(fd, buffer, length, flags);
  if (t_budget.active && n > 0 && (flags & MSG_PEEK) == 0) {
    t_budget.bytes_left -= static_cast<std::size_t>(n);
  }
  return n;
}

extern "C" int poll(pollfd* fds, nfds_t count, int timeout_ms) {
  static auto* const next = app::live::Next<int(pollfd*, nfds_t, int)>("poll");
  if (t_budget.active && count == 1 && (fds[0].events & POLLIN) != 0) {
    const int left = app::live::MillisecondsLeft();
    timeout_ms = timeout_ms < 0 ? left : std::min(timeout_ms, left);
  }
  return next(fds, count, timeout_ms);
}
