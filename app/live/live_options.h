#pragma once
/// The command-line options of `--live` (app/live/live_server.h), apart so that the commands'
/// option structs need nothing else; and the Host names the pages' servers answer to.

#include <optional>
#include <string>
#include <vector>

namespace app::live {

/// What `--live [PORT]` and `--live-bind ADDR` asked for.
struct LiveOptions {
  /// The text after --live: "" for the default port, else a port number (0: any free port);
  /// nullopt: no --live, nothing listens.
  std::optional<std::string> port;
  /// --live-bind: a numeric IPv4 address to listen on instead of 127.0.0.1 ("" = not given).
  std::string bind;

  bool enabled() const { return port.has_value(); }
};

/// `--live` without a number listens here, or on the next free port of the following
/// kLivePortsTried − 1 (so `gaitlab real --live` and `gaitlab emulate --live` run side by side).
inline constexpr int kDefaultLivePort = 8484;
inline constexpr int kLivePortsTried = 16;

/// The Host header values a server bound to `address`:`port` answers to, lower case: the address,
/// 127.0.0.1, localhost and the machine's own host name (and NAME.local), each with the port. Both
/// servers (the live page, `gaitlab view`) refuse a request with any other Host, on every address
/// (DNS rebinding: another site's name that resolves to this machine would make that site's pages
/// same-origin with this one).
std::vector<std::string> ServedHosts(const std::string& address, int port);

}  // namespace app::live
