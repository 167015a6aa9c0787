#pragma once
/// What one connection to the live server may cost it (docs/design.md §13), private to app/live.
///
/// cpp-httplib 0.11 (Debian 12's) reads a request's header lines without a bound on their number
/// or on a line's length before it checks it, and waits up to its read timeout for every byte, so
/// a client that sends one byte every few seconds holds a server thread for as long as it likes.
/// The pool below serves each connection under a budget of bytes and a deadline for its request,
/// which the server's reads (`recv` and `poll` for reading, on the pool's threads only) obey: past
/// either, a read fails as a reset connection does, and httplib drops the client. Every other
/// thread's `recv` and `poll` pass straight through.

#include <chrono>
#include <cstddef>

#include <httplib.h>

namespace app::live {

struct ConnectionLimits {
  /// Bytes one connection may send: its request line, headers and body together.
  std::size_t max_request_bytes = 0;
  /// From the moment a server thread takes the connection, for everything it reads. An event
  /// stream outlives it: it only writes (a client that sends more after the deadline is dropped).
  std::chrono::milliseconds request_timeout{0};
};

/// A pool of `threads` server threads, first come first served, each connection read under
/// `limits`; httplib owns it (Server::new_task_queue).
httplib::TaskQueue* NewLimitedPool(std::size_t threads, ConnectionLimits limits);

}  // namespace app::live
