#include "app/lab/real_run.h"

#include <array>
#include <cerrno>
#include <chrono>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>
#include <poll.h>
#include <spdlog/spdlog.h>

#include "app/lab/live_feeds.h"
#include "app/lab/sim_task.h"
#include "app/lab/usage_error.h"
#include "app/live/live_server.h"
#include "base/files.h"
#include "hw/can_bus.h"
#include "hw/can_log.h"
#include "hw/emergency_stop.h"
#include "hw/motor_emulator.h"
#include "hw/realtime.h"
#include "render/run_figures.h"
#include "sim2d/engines/engines.h"
#include "sim2d/gait.h"
#include "sim2d/tracking_env.h"

namespace app::lab {
namespace {

namespace fs = std::filesystem;

/// The home posture of `config`'s task: the endpoint on the first gait point.
sim2d::JointVector HomePosture(const ExperimentConfig& config) {
  const sim2d::Gait gait(config.task.gait);
  const sim2d::JointVector hint =
      Eigen::Map<const Eigen::Vector3d>(config.task.home_hint_deg.data()) * (M_PI / 180.0);
  const auto q = sim2d::SolveHomePosture(config.limb, gait.points().front().p_W_m, hint);
  if (!q) throw UsageError("the limb cannot reach the first gait point (see gait.* and limb.*)");
  return *q;
}

nlohmann::json ToJson(const hw::Percentiles& p, double scale) {
  return {{"count", p.count},
          {"p50", p.p50 * scale},
          {"p95", p.p95 * scale},
          {"p99", p.p99 * scale},
          {"max", p.max * scale}};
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

// A stop the user asked for (STOP on the live page, q): the stop flag with no signal behind it.
bool OnRequest(const hw::LimbStopped& stop) {
  return stop.cause() == hw::StopCause::kStopRequest && hw::StopSignal() == 0;
}

/// summary.json of a run the limb stopped: what was run before the stop, and the stop.
nlohmann::json StoppedSummary(const std::string& name, const ExperimentConfig& config,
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
                  {"on_request", OnRequest(stop)},
                  {"joint", joint >= 0 ? nlohmann::json(joint + 1) : nlohmann::json(nullptr)},
                  {"can_id", joint >= 0 ? nlohmann::json(config.real.bus.can_id[joint])
                                        : nlohmann::json(nullptr)},
                  {"message", stop.what()}};
  return j;
}

// How often the step reader looks at its stop flag while no line comes.
constexpr int kLinePollMs = 50;

/// Where `gaitlab real` ran, for the torque figure's title (short: it must fit one column). A dry
/// run drives the emulator; a SocketCAN interface other than a virtual one (vcan) is the real
/// limb; over UDP (cannelloni to the robot, or `gaitlab emulate`) or on a vcan it may be either.
std::string RealRunSource(const RealOptions& options) {
  if (options.dry_run) return "emulator (dry run)";
  const hw::BusUri uri = hw::ParseBusUri(options.bus);
  if (uri.kind == hw::BusUri::Kind::kUdp) return "emulator or limb (UDP)";
  if (uri.interface_name.rfind("vcan", 0) == 0)
    return "emulator or limb (" + uri.interface_name + ")";
  return "real limb on " + uri.interface_name;
}

// Where a real run of `run_dir` writes: `out` when given (refused if it holds a run already),
// else the first of RUN_DIR/real, RUN_DIR/real-2, RUN_DIR/real-3, ... that holds none, so every
// real run of a policy is kept (each a run folder that gaitlab compare reads).
fs::path RealRunFolder(const fs::path& run_dir, const std::string& out) {
  if (!out.empty()) {
    if (HoldsRun(out)) {
      throw UsageError("--out " + out +
                       " holds a run already: give another folder (without --out, real runs go "
                       "to RUN_DIR/real, real-2, real-3, ...)");
    }
    return out;
  }
  for (int n = 1;; ++n) {
    const fs::path dir = run_dir / (n == 1 ? std::string("real") : "real-" + std::to_string(n));
    if (!HoldsRun(dir)) return dir;
  }
}

// Whether `fd` may be read without stopping the process: a terminal only when this process is in
// its foreground (a background job that reads its terminal gets SIGTTIN and stops, motors and
// all).
bool MayRead(int fd) {
  if (!isatty(fd)) return true;
  return tcgetpgrp(fd) == getpgrp();
}

}  // namespace

/// Reads lines from a descriptor on a thread of its own: `q` raises the stop request (as STOP on
/// the live page does), and under --step (`on_line` given) any other line sets the run's release
/// flag. Polls, so that the run's end stops and joins it even while no line comes.
class RealRun::LineReader {
 public:
  LineReader(int fd, std::atomic<bool>* on_line)
      : thread_([this, fd, on_line] { Read(fd, on_line); }) {}
  ~LineReader() {
    done_.store(true);
    thread_.join();
  }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

 private:
  void Read(int fd, std::atomic<bool>* on_line) {
    std::array<char, 256> buffer{};
    std::string line;
    while (!done_.load()) {
      pollfd p{fd, POLLIN, 0};
      const int ready = poll(&p, 1, kLinePollMs);
      if (ready < 0 && errno == EINTR) continue;
      if (ready < 0) return;
      if (ready == 0) continue;
      const ssize_t n = read(fd, buffer.data(), buffer.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return;  // end of input: no more steps are released from here
      for (ssize_t i = 0; i < n; ++i) {
        if (buffer[i] != '\n') {
          if (line.size() < buffer.size()) line.push_back(buffer[i]);
          continue;
        }
        const std::size_t begin = line.find_first_not_of(" \t\r");
        const std::size_t end = line.find_last_not_of(" \t\r");
        const std::string word =
            begin == std::string::npos ? "" : line.substr(begin, end - begin + 1);
        line.clear();
        if (word == "q") {
          hw::StopRequested().store(true, std::memory_order_release);
        } else if (on_line != nullptr) {
          on_line->store(true);
        }
      }
    }
  }

  std::atomic<bool> done_{false};
  std::thread thread_;  // last: starts once the flag exists
};

RealRun::RealRun(const RealOptions& options, const RealRunIo& io)
    // Everything that can be refused is checked before anything is written or sent: the
    // experiment, the policy and its fit, the bus URI.
    : options_(options),
      io_(io),
      experiment_(
          LoadExperiment((fs::path(options.run_dir) / "config.yaml").string(), options.sets)) {
  const fs::path run_dir = options_.run_dir;
  const ExperimentConfig& config = experiment_.config;
  RequireRealControlPeriod(config, (run_dir / "config.yaml").string());
  // A policy that does not fit would abort in motor mode; one trained for other drives would drive
  // these as it learnt to drive those.
  try {
    CheckDriveFits(LoadExperiment((run_dir / "config.yaml").string(), {}).config, config,
                   run_dir / "config.yaml");
    controller_ = LoadController(config, run_dir);
  } catch (const UsageError& e) {
    throw UsageError(std::string(e.what()) + "; nothing was sent to the limb");
  }
  interface_name_ = LogInterfaceName(options_.bus);
  out_dir_ = RealRunFolder(run_dir, options_.out_dir);
}

RealRun::~RealRun() = default;

void RealRun::BuildBusStack() {
  const ExperimentConfig& config = experiment_.config;
  live_ = live::MaybeLiveServer(options_.live, live::LiveMode::kReal, experiment_.name);
  // A dry run drives motors emulated on the simulated limb in process and prints every frame sent
  // in candump's log format.
  std::unique_ptr<hw::CanBus> bus;
  if (options_.dry_run) {
    printed_ = hw::CanLog::OnDescriptor(io_.dry_run_frames_fd, interface_name_);
    dry_sim_ = EmulatedLimb(config);
    auto dry =
        std::make_unique<hw::DryRunBus>(EmulatorOf(config), config.real.bus, *dry_sim_, *printed_,
                                        [](const std::string& lag) { spdlog::warn("{}", lag); });
    dry_bus_ = dry.get();
    bus = std::move(dry);
  } else {
    bus = hw::OpenBus(options_.bus);
  }
  fs::create_directories(out_dir_);
  lock_ = std::make_unique<RunFolderLock>(out_dir_);
  LogToRunFolder(out_dir_);
  if (live_) {
    live_->EnableStop();
    live_->Serve("starting");
  }
  base::WriteFileAtomic(out_dir_ / "config.yaml", EmitExperiment(experiment_));
  // Every frame sent and received, for replay and audit (docs/design.md §8).
  can_log_ = hw::CanLog::Create(out_dir_ / "can.log", hw::kCanLogMaxBytes, interface_name_);
  logged_ = std::make_unique<hw::LoggingBus>(std::move(bus), *can_log_);
  spdlog::info("real limb on {}{}: policy of {}, {} cycles; frames in {}", logged_->name(),
               options_.dry_run ? " (dry run)" : "", options_.run_dir, options_.cycles,
               (out_dir_ / "can.log").string());

  hw::InstallStopSignalHandlers();
  hw::InstallCrashHandlers();
  limb_ = std::make_unique<hw::CanLimb>(config.real, LimbModelOf(config), *logged_);
  limb_->SetWarningSink([](const std::string& warning) { spdlog::warn("{}", warning); });
  env_ = std::make_unique<sim2d::TrackingEnv>(*limb_, config.limb, config.terrain, config.task,
                                              EvalSeed(config));
  // q and Enter stop the limb as STOP on the page does; under --step, Enter releases one control
  // step and meanwhile the limb holds its pose under live feedback.
  if (MayRead(io_.step_lines_fd)) {
    step_lines_ =
        std::make_unique<LineReader>(io_.step_lines_fd, options_.step ? &step_release_ : nullptr);
    spdlog::info("q and Enter stop the limb (exit {})", kExitStoppedOnRequest);
  }
  if (options_.step && live_) live_->EnableStep(&step_release_);
  extra_ = TrainingSummary(std::nullopt);
  extra_["scheduling"] = Schedule(config.real.realtime_priority);
  extra_["bus"] = logged_->name();
  extra_["dry_run"] = options_.dry_run;
}

void RealRun::KeepStop(const hw::LimbStopped& stop) {
  // The motors are out of motor mode already. The stop goes to the console and log.txt first;
  // then the run folder keeps what happened: eval.csv of the steps run (EvaluateToCsv) and
  // summary.json.
  spdlog::info("{}", limb_->TimingSummary());
  if (hw::StopSignalCount() > 1) {
    spdlog::warn("{} more signal(s) arrived during the stop and waited for it to finish",
                 hw::StopSignalCount() - 1);
  }
  if (OnRequest(stop)) {
    spdlog::info("stopped on request: {}", stop.what());
  } else {
    spdlog::error("error: {}", stop.what());
  }
  if (live_) live_->PublishStatus("stopped", stop.what());
  stop_ = stop;
}

template <class Step>
void RealRun::Guarded(Step&& step) {
  try {
    step();
  } catch (const hw::LimbStopped& stop) {
    KeepStop(stop);
  } catch (const std::exception& e) {
    // The limb's destructor stops the motors; main says what failed, on the console and in
    // log.txt.
    if (live_) live_->PublishStatus("failed", e.what());
    throw;
  }
}

void RealRun::Start() {
  Guarded([&] {
    if (live_) live_->PublishStatus("homing", "motor mode, then the home posture");
    limb_->Start();
  });
}

void RealRun::RunCycles() {
  if (stop_) return;
  ControllerStep step = controller_.step;
  if (options_.step) {
    step = [this, inner = controller_.step](sim2d::TrackingEnv& e, const Eigen::VectorXd& s) {
      std::cerr << "step " << e.limb_state().t_s << " s, target " << e.target_index()
                << ": press Enter" << std::endl;
      limb_->HoldUntil(step_release_);
      step_release_.store(false);
      return inner(e, s);
    };
  }
  if (live_) step = WatchRealLimb(*live_, *limb_, step, options_.step);
  // The limb stops as soon as the last cycle ends, not after the files are written: uncommanded
  // meanwhile, the motors would go limp.
  const ControllerStep counted = [this, inner = step](sim2d::TrackingEnv& e,
                                                      const Eigen::VectorXd& s) {
    if (steps_ == 0) spdlog::info("homed: the policy drives the limb");
    const sim2d::StepResult r = inner(e, s);
    ++steps_;
    if (r.info.cycle_completed) ++completed_cycles_;
    if (r.done() && ++ended_cycles_ == options_.cycles) limb_->Shutdown();
    return r;
  };
  Guarded([&] {
    metrics_ = EvaluateToCsv(*env_, counted, options_.cycles, experiment_.config, out_dir_);
  });
}

nlohmann::json RealRun::LimbSummary() const {
  nlohmann::json j;
  j["loop_jitter_ms"] = ToJson(limb_->timing().jitter_s(), 1e3);
  j["command_gap_ms"] = ToJson(limb_->timing().command_gap_s(), 1e3);
  j["reply_latency_ms"] = ToJson(limb_->timing().latency_s(), 1e3);
  nlohmann::json first = nlohmann::json::array();
  for (const std::optional<double>& s : limb_->first_reply_latency_s()) {
    first.push_back(s ? nlohmann::json(*s * 1e3) : nlohmann::json(nullptr));
  }
  j["first_reply_latency_ms"] = first;
  if (dry_bus_ != nullptr) {
    const hw::EmulatorCounters c = dry_bus_->emulator().counters();
    j["emulator"] = {{"longest_lag_ms", c.max_lag_s * 1e3},
                     {"lagged_ticks", c.lagged_ticks},
                     {"limp_events", c.limp_events},
                     {"scheduling", dry_bus_->emulator_scheduling()}};
  }
  nlohmann::json temperatures = nlohmann::json::array();
  for (const std::optional<int>& t : limb_->max_temperatures_c()) {
    temperatures.push_back(OrNull(t));
  }
  j["motor_temperature_max_c"] = temperatures;
  j["warnings"] = limb_->counters().warnings;
  j["can_log"] = "can.log";
  return j;
}

void RealRun::WriteSummary() {
  Guarded([&] {
    nlohmann::json summary =
        stop_ ? StoppedSummary(experiment_.name, experiment_.config, extra_, *stop_, steps_,
                               completed_cycles_)
              : EvalSummary(experiment_.name, experiment_.config, *metrics_, extra_);
    summary.update(LimbSummary());
    base::WriteFileAtomic(out_dir_ / "summary.json", summary.dump(2) + "\n");
    if (stop_) return;
    spdlog::info("{}", limb_->TimingSummary());
    spdlog::info("real run: completion {:.3f}, tracking rms {:.3f} mm → {}",
                 metrics_->completion_rate, metrics_->tracking_rms_mm,
                 (out_dir_ / "summary.json").string());
    if (live_) live_->PublishStatus("done", limb_->TimingSummary());
  });
}

int RealRun::Finish() {
  if (!can_log_->error().empty()) spdlog::warn("{}", can_log_->error());
  if (stop_) {
    spdlog::info("stopped after {} steps ({} cycles completed) → {}", steps_, completed_cycles_,
                 (out_dir_ / "summary.json").string());
    return OnRequest(*stop_) ? kExitStoppedOnRequest : 1;
  }
  const ExperimentConfig& config = experiment_.config;
  if (config.output.figures) {
    render::RunFigureOptions figure_options = config.render;
    figure_options.video = false;
    try {
      render::DrawRunFigures(out_dir_.string(), config.sim.control_period_s, figure_options,
                             FigureContext(config, RealRunSource(options_)));
    } catch (const render::DrawingStopped& e) {
      // The limb is already out of motor mode and every cycle recorded: only the figures stop.
      nlohmann::json summary = ReadRunJson(out_dir_ / "summary.json");
      summary["figures_interrupted"] = e.what();
      base::WriteFileAtomic(out_dir_ / "summary.json", summary.dump(2) + "\n");
      const bool on_request = hw::StopSignal() == 0;
      spdlog::info("stopped {}during the figures: {}", on_request ? "on request " : "", e.what());
      return on_request ? kExitStoppedOnRequest : 1;
    }
  }
  return 0;
}

hw::EmulatorConfig EmulatorOf(const ExperimentConfig& config) {
  hw::EmulatorConfig c = config.emulator;
  c.seed = RunSeed(config, SeedStream::kEmulator);
  return c;
}

void RequireRealControlPeriod(const ExperimentConfig& config, const std::string& file) {
  const double period = config.sim.control_period_s;
  if (!(period >= hw::kMinControlPeriod_s && period <= hw::kMaxControlPeriod_s)) {
    throw schema::ConfigError(
        file, 0, "sim.control_period_s",
        "expected a period in [0.001, 0.1] s for a real limb, got " + base::FormatNumber(period));
  }
}

std::string LogInterfaceName(const std::string& bus_uri) {
  const hw::BusUri uri = hw::ParseBusUri(bus_uri);
  return uri.kind == hw::BusUri::Kind::kSocketCan ? uri.interface_name : "can0";
}

std::unique_ptr<sim2d::Plant> EmulatedLimb(const ExperimentConfig& config) {
  std::unique_ptr<sim2d::Plant> sim =
      sim2d::engines::MakePlant(config.engine, hw::EmulatorSimConfig(config.sim), config.limb,
                                config.load, config.terrain, config.motor, MotorWire(config));
  sim->Reset(HomePosture(config));
  return sim;
}

}  // namespace app::lab
