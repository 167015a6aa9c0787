#include "app/lab/run_folder.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>
#include <regex>
#include <stdexcept>

#include <fcntl.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include "app/lab/controllers.h"
#include "app/lab/usage_error.h"
#include "base/files.h"
#include "hw/stop_signal.h"
#include "render/csv.h"

namespace app::lab {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRunLoggerName = "gaitlab";

nlohmann::json OrNull(double v) {
  return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
}

}  // namespace

nlohmann::json EvalMetricsJson(const EvalMetrics& m) {
  return {{"eval_cycles", m.cycles},
          {"completion_rate", m.completion_rate},
          {"tracking_rms_mm", m.tracking_rms_mm},
          {"tracking_max_mm", m.tracking_max_mm},
          {"torque_diff_nm", m.torque_diff_nm},
          {"torque_diff_pairs_nm", m.torque_diff_pairs_nm},
          {"torque_ripple_nm", m.torque_ripple_nm},
          {"steps_per_cycle", OrNull(m.steps_per_cycle)},
          {"cycle_time_s", OrNull(m.cycle_time_s)},
          {"eval_steps", m.steps}};
}

nlohmann::json ParseRunJson(const std::string& text, const std::string& source) {
  const auto bounded = [&source](int depth, nlohmann::json::parse_event_t event, nlohmann::json&) {
    const bool opens = event == nlohmann::json::parse_event_t::object_start ||
                       event == nlohmann::json::parse_event_t::array_start;
    if (opens && depth >= kMaxRunJsonDepth) {
      throw UsageError(source + ": JSON nested more than " + std::to_string(kMaxRunJsonDepth) +
                       " deep (the limit)");
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, bounded);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(source + ": not valid JSON: " + e.what());
  }
}

nlohmann::json ReadRunJson(const fs::path& path) {
  return ParseRunJson(base::ReadFileBounded(path, kMaxRunFileBytes, "run file"), path.string());
}

bool HoldsRun(const fs::path& dir) {
  for (const char* file :
       {"config.yaml", "train.csv", "last.ckpt", "policy.ckpt", "summary.json"}) {
    std::error_code ec;
    if (fs::exists(dir / file, ec)) return true;
  }
  return false;
}

RunFolderLock::RunFolderLock(const fs::path& dir)
    : fd_(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
  if (fd_ < 0) {
    throw std::runtime_error(dir.string() +
                             ": cannot open the run folder: " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    throw std::runtime_error(dir.string() + ": another gaitlab is writing this run folder" +
                             (error == EWOULDBLOCK
                                  ? std::string(" (wait for it to end, or give another --out)")
                                  : std::string(": ") + std::strerror(error)));
  }
  // `.STEM.tmpPID.EXT`: a writer killed between writing a file and renaming it left it.
  static const std::regex kTemporary(R"(\..+\.tmp[0-9]+(\.[^.]*)?)");
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file(ec) && std::regex_match(name, kTemporary)) {
      spdlog::warn("{}: removing {}, left by a writer that was killed", dir.string(), name);
      fs::remove(entry.path(), ec);
    }
  }
}

RunFolderLock::~RunFolderLock() {
  ::close(fd_);  // releases the lock
}

void LogErrorToRunFolder(const std::string& message) {
  for (const spdlog::sink_ptr& sink : spdlog::default_logger()->sinks()) {
    if (auto file = std::dynamic_pointer_cast<spdlog::sinks::basic_file_sink_mt>(sink)) {
      spdlog::logger(kRunLoggerName, file).error("error: {}", message);
      file->flush();
    }
  }
}

void LogToRunFolder(const fs::path& run_dir) {
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>((run_dir / "log.txt").string());
  auto logger =
      std::make_shared<spdlog::logger>(kRunLoggerName, spdlog::sinks_init_list{console, file});
  logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

nlohmann::json TrainingSummary(const std::optional<TrainResult>& r) {
  nlohmann::json j;
  j["cycles_to_converge"] =
      r && r->cycles_to_converge ? nlohmann::json(*r->cycles_to_converge) : nlohmann::json(nullptr);
  j["first_accurate_attempt"] = r && r->first_accurate_attempt
                                    ? nlohmann::json(*r->first_accurate_attempt)
                                    : nlohmann::json(nullptr);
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

void CheckPolicyFits(const agent::Dqn& dqn, const ExperimentConfig& config,
                     const fs::path& checkpoint) {
  const int state_size = config.task.state.size();
  const auto levels = static_cast<int>(config.task.actions.levels_rad_s.size());
  const int actions = levels * levels * levels;
  if (dqn.state_dim() == state_size && dqn.num_actions() == actions) return;
  throw UsageError(
      checkpoint.string() + ": the policy's network takes " + std::to_string(dqn.state_dim()) +
      " state values and chooses among " + std::to_string(dqn.num_actions()) +
      " actions, but this experiment's state has " + std::to_string(state_size) +
      " values (state.*) and its actions.levels_rad_s give " + std::to_string(actions) +
      " actions: the policy was trained for another experiment (use the state and "
      "action keys it was trained with)");
}

void CheckDriveFits(const ExperimentConfig& trained, const ExperimentConfig& config,
                    const fs::path& trained_file) {
  const auto drive = [](const ExperimentConfig& c) {
    return c.real.bus.protocol + " (motor.model " + c.motor.model + ")";
  };
  const bool same = trained.real.bus.protocol == config.real.bus.protocol &&
                    trained.motor.model == config.motor.model;
  if (same || config.real.motor_model_matches) return;
  throw UsageError(
      trained_file.string() + ": the policy was trained for drives that speak " + drive(trained) +
      ": its simulation ran their motor model and wire; this run drives " + drive(config) +
      ": a policy trained for one drive is refused on the other (train one for these "
      "drives, or set real.motor_model_matches=true if their motor model is the "
      "same)");
}

LoadedController LoadController(const ExperimentConfig& config, const fs::path& run_dir,
                                const std::string& checkpoint_name) {
  LoadedController c;
  if (config.controller == "dqn") {
    const fs::path checkpoint = run_dir / checkpoint_name;
    auto dqn = std::make_shared<const agent::Dqn>(agent::Dqn::Load(checkpoint.string()));
    CheckPolicyFits(*dqn, config, checkpoint);
    c.step = [dqn, greedy = GreedyController(*dqn)](
                 sim2d::TrackingEnv& env, const Eigen::VectorXd& s) { return greedy(env, s); };
  } else {
    c.step = IkControllerStep(config);
  }
  return c;
}

render::RunContext FigureContext(const ExperimentConfig& config, const std::string& source) {
  render::RunContext context{source, {}, {}};
  // A stop (SIGINT, SIGTERM, the live page's STOP) ends the drawing too: the video takes minutes.
  context.stop_requested = [] { return hw::StopRequested().load(std::memory_order_acquire); };
  for (int j = 0; j < sim2d::kNumJoints; ++j)
    context.torque_limit_nm[j] = config.motor.joint_torque_limit_nm(j);
  return context;
}

nlohmann::json EvalSummary(const std::string& name, const ExperimentConfig& config,
                           const EvalMetrics& m, const nlohmann::json& extra) {
  nlohmann::json j = extra;
  j["name"] = name;
  j["seed"] = config.seed;
  j["controller"] = config.controller;
  j["load_kg"] = config.load.mass_kg;
  j["gaitlab_version"] = GAITLAB_VERSION;
  j.update(EvalMetricsJson(m));
  return j;
}

EvalMetrics EvaluateToCsv(sim2d::TrackingEnv& env, const ControllerStep& controller, int cycles,
                          const ExperimentConfig& config, const fs::path& out_dir) {
  render::CsvWriter eval_csv(EvalCsvHeader());
  render::CsvWriter gait_csv(GaitCsvHeader());
  auto write_logs = [&] {
    eval_csv.Write((out_dir / "eval.csv").string());
    gait_csv.Write((out_dir / "gait.csv").string());
  };
  EvalMetrics m;
  try {
    m = Evaluate(env, controller, cycles, /*chain_cycles=*/0,
                 EvalLog{&eval_csv, &gait_csv, config.output.eval_log_cycles});
  } catch (...) {
    // An evaluation that fails half-way (the real limb stopped) keeps the steps it ran where it
    // can; the failure that goes on is the evaluation's.
    try {
      write_logs();
    } catch (const std::exception& e) {
      spdlog::warn("{}", e.what());
    }
    throw;
  }
  write_logs();
  spdlog::info(
      "evaluation over {} cycles: completion {:.3f}, tracking rms {:.3f} mm, max {:.3f} mm, "
      "torque difference {:.3f} N·m",
      m.cycles, m.completion_rate, m.tracking_rms_mm, m.tracking_max_mm, m.torque_diff_nm);
  return m;
}

EvalMetrics WriteEvaluation(sim2d::TrackingEnv& env, const ControllerStep& controller, int cycles,
                            const std::string& name, const ExperimentConfig& config,
                            const fs::path& out_dir, const nlohmann::json& extra, bool figures) {
  const EvalMetrics m = EvaluateToCsv(env, controller, cycles, config, out_dir);
  base::WriteFileAtomic(out_dir / "summary.json",
                        EvalSummary(name, config, m, extra).dump(2) + "\n");
  if (figures) {
    render::DrawRunFigures(out_dir.string(), config.sim.control_period_s, config.render,
                           FigureContext(config, "simulation"));
    spdlog::info("figures in {}", (out_dir / "figures").string());
  }
  return m;
}

}  // namespace app::lab
