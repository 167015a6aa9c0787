#include "app/hw_commands.h"

#include <chrono>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "app/lab/experiment.h"
#include "app/lab/live_feeds.h"
#include "app/lab/real_run.h"
#include "app/live/live_server.h"
#include "hw/can_bus.h"
#include "hw/can_log.h"
#include "hw/motor_emulator.h"
#include "hw/realtime.h"
#include "hw/stop_signal.h"
#include "sim2d/plant.h"

namespace app {

int EmulateCommand(const EmulateOptions& options) {
  // The fault flags are the emulator section's keys, checked as any key.
  std::vector<std::string> sets = options.sets;
  auto set = [&sets](const char* key, const std::optional<double>& value) {
    if (value) sets.push_back(std::string(key) + "=" + base::FormatNumber(*value));
  };
  set("emulator.drop_probability", options.drop);
  set("emulator.delay_ms", options.delay_ms);
  set("emulator.garble_probability", options.garble);
  set("emulator.silent_after_s", options.silent_after_s);
  const lab::ExperimentConfig config = lab::LoadConfigOrDefaults(options.experiment, sets);
  lab::RequireRealControlPeriod(config, options.experiment.empty() ? "--set" : options.experiment);
  const std::unique_ptr<live::LiveServer> live =
      live::MaybeLiveServer(options.live, live::LiveMode::kEmulate, "emulator");
  // The console log goes to stderr, as every command's does (the run folder's console sink).
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "", std::make_shared<spdlog::sinks::stderr_color_sink_mt>()));
  std::unique_ptr<hw::CanBus> bus = hw::OpenBus(options.bus);
  std::unique_ptr<hw::CanLog> can_log;
  if (!options.can_log.empty()) {
    can_log = hw::CanLog::Create(options.can_log, hw::kCanLogMaxBytes,
                                 lab::LogInterfaceName(options.bus));
    bus = std::make_unique<hw::LoggingBus>(std::move(bus), *can_log);
  }
  if (live) bus = std::make_unique<lab::LiveBus>(std::move(bus), *live, config);

  const std::unique_ptr<sim2d::Plant> sim = lab::EmulatedLimb(config);
  hw::MotorEmulator emulator(lab::EmulatorOf(config), config.real.bus, *sim);
  emulator.SetLagSink([](const std::string& lag) { spdlog::warn("{}", lag); });
  hw::InstallStopSignalHandlers();
  std::thread timer;
  if (options.duration_s) {
    timer = std::thread([duration = *options.duration_s] {
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
      while (!hw::StopRequested().load() && std::chrono::steady_clock::now() < end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      hw::StopRequested().store(true);
    });
  }
  if (live) {
    live->EnableStop();
    live->Serve("waiting for the limb");
  }
  // The bus is open (a peer's frames wait in its socket from now on): say so, for whoever waits
  // to start a limb on it.
  spdlog::info("ready: emulating three {} motors (CAN ids {}, {}, {}) on {}; Ctrl-C stops",
               emulator.protocol().name(), config.real.bus.can_id[0], config.real.bus.can_id[1],
               config.real.bus.can_id[2], bus->name());
  spdlog::default_logger()->flush();
  // Last, so that the threads started above stay under the default scheduler.
  std::string scheduling = "default";
  if (config.emulator.realtime_priority > 0) {
    const std::string failed =
        hw::RequestRealtimeScheduling(config.emulator.realtime_priority, /*lock_memory=*/false);
    if (failed.empty()) {
      scheduling = "SCHED_FIFO " + std::to_string(config.emulator.realtime_priority);
    } else {
      scheduling = failed;
      spdlog::warn("emulator.realtime_priority {}: {}", config.emulator.realtime_priority, failed);
    }
  }
  emulator.Run(*bus, hw::StopRequested());
  if (timer.joinable()) timer.join();
  const hw::EmulatorCounters c = emulator.counters();
  spdlog::info(
      "emulator stopped: {} frames received, {} commands applied, {} replies sent, {} dropped, "
      "{} garbled, {} silenced, {} limp events; longest lag behind the wall clock {:.1f} ms ({} "
      "ticks over {:.1f} ms) under {}",
      c.frames_received, c.commands_applied, c.replies_sent, c.dropped, c.garbled, c.silenced,
      c.limp_events, c.max_lag_s * 1e3, c.lagged_ticks, config.emulator.lag_warn_ms, scheduling);
  return 0;
}

int RealCommand(const RealOptions& options) {
  lab::RealRun run(options);
  run.BuildBusStack();
  run.Start();
  run.RunCycles();
  run.WriteSummary();
  return run.Finish();
}

}  // namespace app
