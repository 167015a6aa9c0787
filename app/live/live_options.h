#pragma once
/// The command-line options of `--live` (app/live/live_server.h), apart so that the commands'
/// option structs need nothing else.

#include <optional>
#include <string>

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

}  // namespace app::live
