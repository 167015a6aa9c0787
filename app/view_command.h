#pragma once
/// `gaitlab view RUNS_DIR... [--port PORT]` (docs/design.md §13): the live page's charts over run
/// folders, finished or being written (app/live/view_server.h).

#include <string>
#include <vector>

namespace app {

struct ViewOptions {
  std::vector<std::string> runs_dirs;
  std::string port;             ///< "" for the default port, 0 for any free one
  std::vector<int> live_ports;  ///< --live pages on 127.0.0.1 shown beside the folders' runs
};
/// Serves until SIGINT or SIGTERM; returns the exit code. @throws std::invalid_argument for a
/// RUNS_DIR that does not exist or holds no run, or a bad port.
int ViewCommand(const ViewOptions& options);

}  // namespace app
