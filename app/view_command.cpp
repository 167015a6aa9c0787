#include "app/view_command.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "app/live/view_server.h"
#include "hw/stop_signal.h"

namespace app {

namespace {
// How often the waiting main thread looks at the stop flag.
constexpr auto kStopPoll = std::chrono::milliseconds(100);
}  // namespace

int ViewCommand(const ViewOptions& options) {
  live::ViewOptions view;
  view.runs_dirs.assign(options.runs_dirs.begin(), options.runs_dirs.end());
  view.port = options.port;
  view.live_ports = options.live_ports;
  live::ViewServer server(view);
  // The console log goes to stderr, as every command's does; stdout has the URL alone.
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "", std::make_shared<spdlog::sinks::stderr_color_sink_mt>()));
  hw::InstallStopSignalHandlers();
  server.Serve();
  // The URL on stdout, alone on its line, for scripts; the log says more.
  std::printf("%s\n", server.url().c_str());
  std::fflush(stdout);
  spdlog::info("view: {} ({} run folders; open it in a browser; Ctrl-C ends it)", server.url(),
               server.runs_found());
  while (!hw::StopRequested().load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(kStopPoll);
  }
  spdlog::info("view: stopped");
  return 0;
}

}  // namespace app
