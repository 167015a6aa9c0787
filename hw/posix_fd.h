#pragma once
/// Internal to hw: an owned POSIX file descriptor and a nanosecond-resolution wait for input.

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>

#include <poll.h>
#include <unistd.h>

namespace hw::internal {

/// Owns a file descriptor; closes it on destruction.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_ = -1;
};

/// What a wait for input ended with.
enum class WaitResult { kReadable, kTimeout, kError };

/// Waits up to `timeout` for `fd` to become readable. ppoll rather than poll: its timeout has
/// nanosecond resolution, so a control loop can wait for a deadline that is not a whole
/// millisecond.
inline WaitResult WaitReadable(int fd, std::chrono::nanoseconds timeout) {
  if (timeout.count() < 0) timeout = std::chrono::nanoseconds(0);
  const auto secs = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(secs.count());
  ts.tv_nsec = static_cast<long>((timeout - secs).count());
  pollfd pfd{};
  pfd.fd = fd;
  pfd.events = POLLIN;
  const int n = ::ppoll(&pfd, 1, &ts, nullptr);
  if (n < 0) return errno == EINTR ? WaitResult::kTimeout : WaitResult::kError;
  if (n == 0) return WaitResult::kTimeout;
  return (pfd.revents & POLLIN) ? WaitResult::kReadable : WaitResult::kError;
}

/// `what: strerror(errno)`.
inline std::string ErrnoText(const std::string& what, int err) {
  return what + ": " + std::strerror(err);
}

}  // namespace hw::internal
