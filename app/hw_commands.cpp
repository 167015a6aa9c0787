// gaitlab emulate and gaitlab real: the limb behind the motor protocol, and the policy on a limb
// over CAN.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "app/commands.h"
#include "app/experiment.h"
#include "app/run.h"
#include "hw/can_bus.h"
#include "hw/can_limb.h"
#include "hw/motor_emulator.h"
#include "sim2d/gait.h"
#include "sim2d/sim_limb.h"
#include "sim2d/tracking_env.h"

namespace app {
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

}  // namespace

int EmulateCommand(const EmulateOptions& options) {
  const ExperimentConfig config = LoadConfigOrDefaults(options.experiment, options.sets);
  hw::EmulatorConfig emulator_config = MakeEmulatorConfig(config);
  emulator_config.drop_probability = options.drop;
  emulator_config.delay_ms = options.delay_ms;
  emulator_config.garble_probability = options.garble;
  emulator_config.silent_after_s = options.silent_after_s.value_or(0.0);
  emulator_config.Validate();
  std::unique_ptr<hw::CanBus> bus = hw::OpenBus(options.bus);

  sim2d::SimLimb sim(config.sim, config.limb, config.load, config.terrain);
  sim.Reset(HomePosture(config));
  hw::MotorEmulator emulator(emulator_config, sim);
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
  spdlog::info("emulating three MIT motors (CAN ids {}, {}, {}) on {}; Ctrl-C stops",
               emulator_config.joints[0].can_id, emulator_config.joints[1].can_id,
               emulator_config.joints[2].can_id, bus->name());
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
  const fs::path run_dir = options.run_dir;
  const Experiment<ExperimentConfig> experiment =
      LoadExperiment((run_dir / "config.yaml").string(), options.sets);
  const ExperimentConfig& config = experiment.config;
  const hw::CanLimbConfig limb_config = MakeCanLimbConfig(config);
  LoadedController controller = LoadController(config, run_dir);
  const fs::path out_dir = options.out_dir.empty() ? run_dir / "real" : fs::path(options.out_dir);

  // A dry run drives motors emulated on the simulated limb in process and prints every frame sent.
  std::unique_ptr<sim2d::SimLimb> dry_sim;
  std::unique_ptr<hw::CanBus> bus;
  if (options.dry_run) {
    dry_sim =
        std::make_unique<sim2d::SimLimb>(config.sim, config.limb, config.load, config.terrain);
    dry_sim->Reset(HomePosture(config));
    bus = std::make_unique<hw::DryRunBus>(MakeEmulatorConfig(config), *dry_sim, std::cout);
  } else {
    bus = hw::OpenBus(options.bus);
  }
  fs::create_directories(out_dir);
  LogToRunFolder(out_dir);
  WriteFileAtomic(out_dir / "config.yaml",
                  EmitExperiment(config, experiment.name, experiment.description));
  spdlog::info("real limb on {}{}: policy of {}, {} cycles", bus->name(),
               options.dry_run ? " (dry run)" : "", run_dir.string(), options.cycles);

  hw::InstallStopSignalHandlers();
  hw::CanLimb limb(limb_config, *bus);
  limb.Start();
  sim2d::TrackingEnv env(limb, config.limb, config.terrain, config.task, EvalSeed(config));

  ControllerStep step = controller.step;
  std::atomic<bool> enter{false};
  if (options.step) {
    // Enter releases one control step; meanwhile the limb holds its pose under live feedback.
    std::thread([&enter] {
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
  nlohmann::json extra = TrainingSummary(std::nullopt);
  extra["bus"] = bus->name();
  extra["dry_run"] = options.dry_run;
  const EvalMetrics m =
      WriteEvaluation(env, step, options.cycles, experiment.name, config, out_dir, extra, false);
  limb.Shutdown();
  // The loop's timing goes beside the tracking numbers.
  nlohmann::json summary = nlohmann::json::parse(ReadFile(out_dir / "summary.json"));
  summary["loop_jitter_ms"] = ToJson(limb.jitter_s(), 1e3);
  summary["reply_latency_ms"] = ToJson(limb.latency_s(), 1e3);
  WriteFileAtomic(out_dir / "summary.json", summary.dump(2) + "\n");
  spdlog::info("{}", limb.TimingSummary());
  spdlog::info("real run: completion {:.3f}, tracking rms {:.3f} mm → {}", m.completion_rate,
               m.tracking_rms_mm, (out_dir / "summary.json").string());
  if (config.output.figures) {
    render::RunFigureOptions figure_options = config.render;
    figure_options.video = false;
    figure_options.control_period_s = config.sim.control_period_s;
    render::DrawRunFigures(out_dir.string(), figure_options);
  }
  return 0;
}

}  // namespace app
