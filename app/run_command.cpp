// gaitlab run and gaitlab eval: an experiment file in, a run folder out (DESIGN §6).

#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "app/commands.h"
#include "app/evaluate.h"
#include "app/experiment.h"
#include "app/run_folder.h"
#include "app/sweep.h"
#include "app/trainer.h"
#include "render/figures.h"

namespace app {
namespace {

namespace fs = std::filesystem;

/// Logs to the console and to RUN_DIR/log.txt (appending, so --resume and eval keep the history).
void LogToRunFolder(const fs::path& run_dir) {
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>((run_dir / "log.txt").string());
  auto logger = std::make_shared<spdlog::logger>("gaitlab", spdlog::sinks_init_list{console, file});
  logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

nlohmann::json OrNull(double v) {
  return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
}

/// summary.json: the evaluation metrics of `m` and the training part of `train` (DESIGN §4).
nlohmann::json Summary(const std::string& name, const ExperimentConfig& config,
                       const EvalMetrics& m, const nlohmann::json& train_part) {
  nlohmann::json j = train_part;
  j["name"] = name;
  j["seed"] = config.seed;
  j["controller"] = config.controller;
  j["load_kg"] = config.load.mass_kg;
  j["gaitlab_version"] = GAITLAB_VERSION;
  j["eval_cycles"] = m.cycles;
  j["completion_rate"] = m.completion_rate;
  j["tracking_rms_mm"] = m.tracking_rms_mm;
  j["tracking_max_mm"] = m.tracking_max_mm;
  j["torque_diff_nm"] = m.torque_diff_nm;
  j["torque_diff_pairs_nm"] = m.torque_diff_pairs_nm;
  j["steps_per_cycle"] = OrNull(m.steps_per_cycle);
  j["cycle_time_s"] = OrNull(m.cycle_time_s);
  j["eval_steps"] = m.steps;
  return j;
}

nlohmann::json TrainPart(const std::optional<TrainResult>& r) {
  nlohmann::json j;
  j["cycles_to_converge"] =
      r && r->cycles_to_converge ? nlohmann::json(*r->cycles_to_converge) : nlohmann::json(nullptr);
  j["train_cycles"] = r ? r->attempts : 0;
  j["train_steps"] = r ? r->steps : 0;
  j["train_wall_s"] = r ? r->wall_s : 0.0;
  j["train_steps_per_s"] = r && r->wall_s > 0 ? r->steps / r->wall_s : 0.0;
  nlohmann::json causes;
  for (int c = 0; c < sim2d::kNumFailCauses; ++c) {
    const auto cause = static_cast<sim2d::FailCause>(c);
    causes[cause == sim2d::FailCause::kNone ? "completed" : sim2d::ToString(cause)] =
        r ? r->fail_causes[c] : 0;
  }
  j["fail_causes"] = causes;
  return j;
}

/// The controller of `config` for a run folder: the greedy policy of policy.ckpt, or the IK
/// baseline.
struct LoadedController {
  std::optional<agent::Dqn> dqn;
  ControllerStep step;
};

LoadedController LoadController(const ExperimentConfig& config, const fs::path& run_dir) {
  LoadedController c;
  if (config.controller == "dqn") {
    c.dqn = agent::Dqn::Load((run_dir / "policy.ckpt").string());
    c.step = GreedyController(*c.dqn);
  } else {
    c.step = IkControllerStep(config);
  }
  return c;
}

/// The final evaluation: eval.csv, gait.csv, summary.json, then the figures.
void EvaluateIntoRunFolder(const std::string& name, const ExperimentConfig& config, int cycles,
                           const fs::path& run_dir, const nlohmann::json& train_part,
                           bool figures) {
  LoadedController controller = LoadController(config, run_dir);
  CsvTable eval_csv(EvalCsvHeader());
  CsvTable gait_csv(GaitCsvHeader());
  const EvalMetrics m = EvaluateFresh(config, controller.step, cycles,
                                      EvalLog{&eval_csv, &gait_csv, config.output.eval_log_cycles});
  eval_csv.Write(run_dir / "eval.csv");
  gait_csv.Write(run_dir / "gait.csv");
  WriteFileAtomic(run_dir / "summary.json", Summary(name, config, m, train_part).dump(2) + "\n");
  spdlog::info(
      "evaluation over {} cycles: completion {:.3f}, tracking rms {:.3f} mm, max {:.3f} mm, "
      "torque difference {:.3f} N·m",
      m.cycles, m.completion_rate, m.tracking_rms_mm, m.tracking_max_mm, m.torque_diff_nm);
  if (figures) {
    render::RunFigureOptions options = config.render;
    options.control_period_s = config.sim.control_period_s;
    render::DrawRunFigures(run_dir.string(), options);
    spdlog::info("figures in {}", (run_dir / "figures").string());
  }
}

}  // namespace

int RunSingle(const std::string& name, const std::string& description,
              const ExperimentConfig& config, const fs::path& run_dir, bool resume,
              bool no_figures) {
  if (resume && !fs::exists(run_dir / "last.ckpt")) {
    throw UsageError("--resume: " + (run_dir / "last.ckpt").string() +
                     " does not exist (nothing to resume; run without --resume)");
  }
  fs::create_directories(run_dir);
  LogToRunFolder(run_dir);
  WriteFileAtomic(run_dir / "config.yaml", EmitExperiment(config, name, description));
  spdlog::info("run {} → {} (seed {}, controller {})", name, run_dir.string(), config.seed,
               config.controller);

  std::optional<TrainResult> trained;
  if (config.controller == "dqn") trained = Train(config, run_dir, resume);
  if (trained) {
    spdlog::info(
        "trained {} attempts, {} steps in {:.1f} s ({:.0f} steps/s); converged after {}",
        trained->attempts, trained->steps, trained->wall_s,
        trained->wall_s > 0 ? trained->steps / trained->wall_s : 0.0,
        trained->cycles_to_converge ? std::to_string(*trained->cycles_to_converge) : "never");
  }
  EvaluateIntoRunFolder(name, config, config.eval.cycles, run_dir, TrainPart(trained),
                        config.output.figures && !no_figures);
  std::cout << (run_dir / "summary.json").string() << "\n";
  return 0;
}

int RunCommand(const RunOptions& options) {
  if (options.list_keys || options.list_keys_markdown) {
    const auto keys = ExperimentSchema().Keys();
    std::cout << (options.list_keys_markdown ? ListKeysMarkdown(keys) : ListKeysText(keys));
    return 0;
  }
  std::vector<std::string> sets = options.sets;
  if (options.seed) sets.push_back("seed=" + std::to_string(*options.seed));
  // Everything is validated before anything is written.
  const Experiment<ExperimentConfig> experiment = LoadExperiment(options.experiment, sets);
  const fs::path out = options.out_dir;
  if (!experiment.sweep.empty() || options.print_runs || options.variant) {
    return RunSweep(experiment, options);
  }
  return RunSingle(experiment.name, experiment.description, experiment.config,
                   out / experiment.name, options.resume, options.no_figures);
}

int EvalCommand(const EvalOptions& options) {
  const fs::path run_dir = options.run_dir;
  const fs::path config_file = run_dir / "config.yaml";
  const Experiment<ExperimentConfig> experiment =
      LoadExperiment(config_file.string(), options.sets);
  nlohmann::json train_part = TrainPart(std::nullopt);
  if (fs::exists(run_dir / "summary.json")) {
    const nlohmann::json old = nlohmann::json::parse(ReadFile(run_dir / "summary.json"));
    for (const char* key : {"cycles_to_converge", "train_cycles", "train_steps", "train_wall_s",
                            "train_steps_per_s", "fail_causes"}) {
      if (old.contains(key)) train_part[key] = old[key];
    }
  }
  LogToRunFolder(run_dir);
  EvaluateIntoRunFolder(experiment.name, experiment.config,
                        options.cycles.value_or(experiment.config.eval.cycles), run_dir, train_part,
                        experiment.config.output.figures && !options.no_figures);
  std::cout << (run_dir / "summary.json").string() << "\n";
  return 0;
}

}  // namespace app
