#include "app/hw_commands.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include "app/lab/experiment.h"
#include "app/lab/live_feeds.h"
#include "app/lab/run_folder.h"
#include "app/lab/sim_task.h"
#include "app/lab/usage_error.h"
#include "app/live/live_server.h"
#include "base/files.h"
#include "hw/can_bus.h"
#include "hw/can_limb.h"
#include "hw/can_log.h"
#include "hw/emergency_stop.h"
#include "hw/motor_emulator.h"
#include "hw/realtime.h"
#include "sim2d/gait.h"
#include "sim2d/sim_limb.h"
#include "sim2d/tracking_env.h"

namespace app {
namespace {

namespace fs = std::filesystem;

/// The home posture of `config`'s task: the endpoint on the first gait point.
sim2d::JointVector HomePosture(const lab::ExperimentConfig& config) {
  const sim2d::Gait gait(config.task.gait);
  const sim2d::JointVector hint =
      Eigen::Map<const Eigen::Vector3d>(config.task.home_hint_deg.data()) * (M_PI / 180.0);
  const auto q = sim2d::SolveHomePosture(config.limb, gait.points().front().p_W_m, hint);
  if (!q)
    throw lab::UsageError("the limb cannot reach the first gait point (see gait.* and limb.*)");
  return *q;
}

nlohmann::json ToJson(const hw::Percentiles& p, double scale) {
  return {{"count", p.count},
          {"p50", p.p50 * scale},
          {"p95", p.p95 * scale},
          {"p99", p.p99 * scale},
          {"max", p.max * scale}};
}

/// The emulator of `config`, its fault generator seeded from the experiment's seed.
hw::EmulatorConfig EmulatorOf(const lab::ExperimentConfig& config) {
  hw::EmulatorConfig c = config.emulator;
  c.seed = lab::RunSeed(config, lab::SeedStream::kEmulator);
  return c;
}

/// A real limb runs at [1, 100] ms: a shorter simulated period is fine, not on the bus.
void RequireRealControlPeriod(const lab::ExperimentConfig& config, const std::string& file) {
  const double period = config.sim.control_period_s;
  if (!(period >= hw::kMinControlPeriod_s && period <= hw::kMaxControlPeriod_s)) {
    throw schema::ConfigError(
        file, 0, "sim.control_period_s",
        "expected a period in [0.001, 0.1] s for a real limb, got " + base::FormatNumber(period));
  }
}

/// The interface column of a frame log: the socketcan: interface, else can0 (a udp: bus reaches the
/// robot's interface through cannelloni, whose -I names it there).
std::string LogInterfaceName(const std::string& bus_uri) {
  const hw::BusUri uri = hw::ParseBusUri(bus_uri);
  return uri.kind == hw::BusUri::Kind::kSocketCan ? uri.interface_name : "can0";
}

/// Writes `message` to the run folder's log.txt only (main prints it on the console).
void LogErrorToRunFolder(const std::string& message) {
  for (const spdlog::sink_ptr& sink : spdlog::default_logger()->sinks()) {
    if (auto file = std::dynamic_pointer_cast<spdlog::sinks::basic_file_sink_mt>(sink)) {
      spdlog::logger("gaitlab", file).error("error: {}", message);
      file->flush();
    }
  }
}

nlohmann::json OrNull(const std::optional<int>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

// Puts this thread, the control loop's, under SCHED_FIFO at real.realtime_priority (0 leaves the
// default scheduler; the memory stays unlocked, see CanLimbConfig). Returns what the loop runs
// under.
std::string Schedule(int priority) {
  if (priority == 0) return "default";
  const std::string failed = hw::RequestRealtimeScheduling(priority, /*lock_memory=*/false);
  if (!failed.empty()) {
    spdlog::warn("real.realtime_priority {}: {}", priority, failed);
    return failed;
  }
  spdlog::info("control loop under SCHED_FIFO {}", priority);
  return "SCHED_FIFO " + std::to_string(priority);
}

/// What the limb's own bookkeeping adds to summary.json: the loop's timing, the motors' highest
/// temperatures and the frame log.
nlohmann::json LimbSummary(const hw::CanLimb& limb) {
  nlohmann::json j;
  j["loop_jitter_ms"] = ToJson(limb.jitter_s(), 1e3);
  j["reply_latency_ms"] = ToJson(limb.latency_s(), 1e3);
  nlohmann::json temperatures = nlohmann::json::array();
  for (const std::optional<int>& t : limb.max_temperatures_c()) temperatures.push_back(OrNull(t));
  j["motor_temperature_max_c"] = temperatures;
  j["warnings"] = limb.counters().warnings;
  j["can_log"] = "can.log";
  return j;
}

/// summary.json of a run the limb stopped: what was run before the stop, and the stop.
nlohmann::json StoppedSummary(const std::string& name, const lab::ExperimentConfig& config,
                              const nlohmann::json& extra, const hw::LimbStopped& stop,
                              long long steps, int completed_cycles) {
  nlohmann::json j = extra;
  j["name"] = name;
  j["seed"] = config.seed;
  j["controller"] = config.controller;
  j["gaitlab_version"] = GAITLAB_VERSION;
  j["eval_steps"] = steps;
  j["completed_cycles"] = completed_cycles;
  const int joint = stop.joint();
  j["stopped"] = {{"cause", hw::ToString(stop.cause())},
                  {"joint", joint >= 0 ? nlohmann::json(joint + 1) : nlohmann::json(nullptr)},
                  {"can_id", joint >= 0 ? nlohmann::json(config.real.bus.can_id[joint])
                                        : nlohmann::json(nullptr)},
                  {"message", stop.what()}};
  return j;
}

/// The simulated limb emulated motors turn: the experiment's limb, load and motors, ticking at the
/// simulation's sub-step, posed at the home posture.
std::unique_ptr<sim2d::SimLimb> EmulatedLimb(const lab::ExperimentConfig& config) {
  auto sim = std::make_unique<sim2d::SimLimb>(hw::EmulatorSimConfig(config.sim), config.limb,
                                              config.load, config.terrain, config.motor);
  sim->Reset(HomePosture(config));
  return sim;
}

}  // namespace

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
  RequireRealControlPeriod(config, options.experiment.empty() ? "--set" : options.experiment);
  const std::unique_ptr<live::LiveServer> live =
      live::MaybeLiveServer(options.live, live::LiveMode::kEmulate, "emulator");
  // The console log goes to stderr, as every command's does (the run folder's console sink).
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "", std::make_shared<spdlog::sinks::stderr_color_sink_mt>()));
  std::unique_ptr<hw::CanBus> bus = hw::OpenBus(options.bus);
  std::unique_ptr<hw::CanLog> can_log;
  if (!options.can_log.empty()) {
    can_log =
        hw::CanLog::Create(options.can_log, hw::kCanLogMaxBytes, LogInterfaceName(options.bus));
    bus = std::make_unique<hw::LoggingBus>(std::move(bus), *can_log);
  }
  if (live) bus = std::make_unique<lab::LiveBus>(std::move(bus), *live, config);

  const std::unique_ptr<sim2d::SimLimb> sim = EmulatedLimb(config);
  hw::MotorEmulator emulator(EmulatorOf(config), config.real.bus, *sim);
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
  spdlog::info("ready: emulating three MIT motors (CAN ids {}, {}, {}) on {}; Ctrl-C stops",
               config.real.bus.can_id[0], config.real.bus.can_id[1], config.real.bus.can_id[2],
               bus->name());
  spdlog::default_logger()->flush();
  emulator.Run(*bus, hw::StopRequested());
  if (timer.joinable()) timer.join();
  const hw::EmulatorCounters c = emulator.counters();
  spdlog::info(
      "emulator stopped: {} frames received, {} commands applied, {} replies sent, {} dropped, "
      "{} garbled, {} silenced, {} limp events",
      c.frames_received, c.commands_applied, c.replies_sent, c.dropped, c.garbled, c.silenced,
      c.limp_events);
  return 0;
}

int RealCommand(const RealOptions& options) {
  // Everything that can be refused is checked before anything is written or sent: the experiment,
  // the policy and its fit, the bus URI.
  const fs::path run_dir = options.run_dir;
  const schema::Experiment<lab::ExperimentConfig> experiment =
      lab::LoadExperiment((run_dir / "config.yaml").string(), options.sets);
  const lab::ExperimentConfig& config = experiment.config;
  RequireRealControlPeriod(config, (run_dir / "config.yaml").string());
  // A policy that does not fit would abort in motor mode.
  lab::LoadedController controller = [&] {
    try {
      return lab::LoadController(config, run_dir);
    } catch (const lab::UsageError& e) {
      throw lab::UsageError(std::string(e.what()) + "; nothing was sent to the limb");
    }
  }();
  const std::string interface_name = LogInterfaceName(options.bus);
  const fs::path out_dir = options.out_dir.empty() ? run_dir / "real" : fs::path(options.out_dir);
  const std::unique_ptr<live::LiveServer> live =
      live::MaybeLiveServer(options.live, live::LiveMode::kReal, experiment.name);

  // A dry run drives motors emulated on the simulated limb in process and prints every frame sent
  // in candump's log format.
  std::unique_ptr<hw::CanLog> printed;
  std::unique_ptr<sim2d::SimLimb> dry_sim;
  std::unique_ptr<hw::CanBus> bus;
  if (options.dry_run) {
    printed = hw::CanLog::OnDescriptor(STDOUT_FILENO, interface_name);
    dry_sim = EmulatedLimb(config);
    bus = std::make_unique<hw::DryRunBus>(EmulatorOf(config), config.real.bus, *dry_sim, *printed);
  } else {
    bus = hw::OpenBus(options.bus);
  }
  fs::create_directories(out_dir);
  lab::LogToRunFolder(out_dir);
  if (live) {
    live->EnableStop();
    live->Serve("starting");
  }
  base::WriteFileAtomic(out_dir / "config.yaml", lab::EmitExperiment(experiment));
  // Every frame sent and received, for replay and audit (docs/design.md §8).
  const std::unique_ptr<hw::CanLog> can_log =
      hw::CanLog::Create(out_dir / "can.log", hw::kCanLogMaxBytes, interface_name);
  hw::LoggingBus logged(std::move(bus), *can_log);
  spdlog::info("real limb on {}{}: policy of {}, {} cycles; frames in {}", logged.name(),
               options.dry_run ? " (dry run)" : "", run_dir.string(), options.cycles,
               (out_dir / "can.log").string());

  hw::InstallStopSignalHandlers();
  hw::InstallCrashHandlers();
  hw::CanLimb limb(config.real, lab::LimbModelOf(config), logged);
  limb.SetWarningSink([](const std::string& warning) { spdlog::warn("{}", warning); });
  sim2d::TrackingEnv env(limb, config.limb, config.terrain, config.task, lab::EvalSeed(config));

  lab::ControllerStep step = controller.step;
  // Static: the stdin thread and the live page's STEP may set it until the process ends.
  static std::atomic<bool> enter{false};
  if (options.step) {
    // Enter releases one control step; meanwhile the limb holds its pose under live feedback.
    std::thread([] {
      std::string line;
      while (std::getline(std::cin, line)) enter.store(true);
    }).detach();
    step = [&, inner = controller.step](sim2d::TrackingEnv& e, const Eigen::VectorXd& s) {
      std::cerr << "step " << e.limb_state().t_s << " s, target " << e.target_index()
                << ": press Enter" << std::endl;
      limb.HoldUntil(enter);
      enter.store(false);
      return inner(e, s);
    };
  }
  if (live) {
    if (options.step) live->EnableStep(&enter);
    step = lab::WatchRealLimb(*live, limb, step, options.step);
  }
  // How far the run got, for the summary of a stop. The limb stops as soon as the last cycle
  // ends, not after the files are written: uncommanded meanwhile, the motors would go limp.
  long long steps = 0;
  int ended_cycles = 0, completed_cycles = 0;
  const lab::ControllerStep counted = [&, inner = step](sim2d::TrackingEnv& e,
                                                        const Eigen::VectorXd& s) {
    if (steps == 0) spdlog::info("homed: the policy drives the limb");
    const sim2d::StepResult r = inner(e, s);
    ++steps;
    if (r.info.cycle_completed) ++completed_cycles;
    if (r.done() && ++ended_cycles == options.cycles) limb.Shutdown();
    return r;
  };
  nlohmann::json extra = lab::TrainingSummary(std::nullopt);
  extra["scheduling"] = Schedule(config.real.realtime_priority);
  extra["bus"] = logged.name();
  extra["dry_run"] = options.dry_run;
  try {
    if (live) live->PublishStatus("homing", "motor mode, then the home posture");
    limb.Start();
    const lab::EvalMetrics m = lab::WriteEvaluation(env, counted, options.cycles, experiment.name,
                                                    config, out_dir, extra, false);
    nlohmann::json summary = nlohmann::json::parse(
        base::ReadFileBounded(out_dir / "summary.json", lab::kMaxRunFileBytes, "summary"));
    summary.update(LimbSummary(limb));
    base::WriteFileAtomic(out_dir / "summary.json", summary.dump(2) + "\n");
    spdlog::info("{}", limb.TimingSummary());
    spdlog::info("real run: completion {:.3f}, tracking rms {:.3f} mm → {}", m.completion_rate,
                 m.tracking_rms_mm, (out_dir / "summary.json").string());
    if (live) live->PublishStatus("done", limb.TimingSummary());
  } catch (const hw::LimbStopped& stop) {
    // The motors are out of motor mode already. The stop goes to the console and log.txt first;
    // then the run folder keeps what happened: eval.csv of the steps run (WriteEvaluation) and
    // summary.json.
    spdlog::info("{}", limb.TimingSummary());
    if (hw::StopSignalCount() > 1) {
      spdlog::warn("{} more signal(s) arrived during the stop and waited for it to finish",
                   hw::StopSignalCount() - 1);
    }
    spdlog::error("error: {}", stop.what());
    if (live) live->PublishStatus("stopped", stop.what());
    nlohmann::json summary =
        StoppedSummary(experiment.name, config, extra, stop, steps, completed_cycles);
    summary.update(LimbSummary(limb));
    base::WriteFileAtomic(out_dir / "summary.json", summary.dump(2) + "\n");
    if (!can_log->error().empty()) spdlog::warn("{}", can_log->error());
    spdlog::info("stopped after {} steps ({} cycles completed) → {}", steps, completed_cycles,
                 (out_dir / "summary.json").string());
    return 1;
  } catch (const std::exception& e) {
    // The limb's destructor stops the motors; main says what failed on the console.
    LogErrorToRunFolder(e.what());
    if (live) live->PublishStatus("failed", e.what());
    throw;
  }
  if (!can_log->error().empty()) spdlog::warn("{}", can_log->error());
  if (config.output.figures) {
    render::RunFigureOptions figure_options = config.render;
    figure_options.video = false;
    render::DrawRunFigures(out_dir.string(), config.sim.control_period_s, figure_options);
  }
  return 0;
}

}  // namespace app
