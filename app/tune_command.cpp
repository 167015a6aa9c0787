#include "app/tune_command.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app/lab/experiment.h"
#include "app/lab/run_folder.h"
#include "app/lab/tune_space.h"
#include "app/lab/usage_error.h"
#include "app/run_command.h"
#include "base/files.h"
#include "render/compare_figures.h"
#include "render/csv.h"
#include "render/tune_figures.h"

extern char** environ;

namespace app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The objective in words (tune_space.h, TuneSettings::objective).
std::string ObjectiveText(const lab::TuneSettings& s) {
  if (s.objective == "torque_balance") {
    return fmt::format(
        "worst seed's torque-difference reduction against the seed without the term (validation "
        "completion ≥ {:g})",
        s.min_completion);
  }
  return "worst seed's score (completion − rms/10 m)";
}

// The objective as the history figure's axis names it: as short as the tracking one.
std::string ObjectiveAxis(const lab::TuneSettings& s) {
  return s.objective == "torque_balance" ? "worst seed's torque reduction 1 − D/D0"
                                         : ObjectiveText(s);
}

void CheckStudyName(const std::string& name) {
  const bool ok = !name.empty() && name.front() != '.' &&
                  name.find_first_not_of(
                      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                      "0123456789._-") == std::string::npos;
  if (!ok) {
    throw lab::UsageError("--study '" + name +
                          "': expected letters, digits, '.', '_' or '-', not starting with '.' "
                          "(it names the study's folder too)");
  }
}

// Optuna's RDB storages gaitlab supports: a SQLite file, or a PostgreSQL server.
void CheckStorage(const std::string& url) {
  for (const char* scheme : {"sqlite:///", "postgresql://", "postgresql+psycopg2://"}) {
    if (url.rfind(scheme, 0) == 0) return;
  }
  throw lab::UsageError("--storage '" + url +
                        "': expected sqlite:///PATH (a file; sqlite:////ABSOLUTE/PATH) or "
                        "postgresql://USER[:PASSWORD]@HOST[:PORT]/DATABASE");
}

// A sweep over anything but the seed is refused: a study tunes one experiment, on its own seeds.
void CheckOneExperiment(const schema::Experiment<lab::ExperimentConfig>& experiment,
                        const std::string& path) {
  std::set<std::string> swept;
  for (const schema::SweepVariant& v : experiment.sweep) {
    for (const schema::Assignment& a : v.assignments) swept.insert(a.key);
  }
  swept.erase("seed");
  if (!swept.empty()) {
    std::string keys;
    for (const std::string& k : swept) keys += (keys.empty() ? "" : ", ") + k;
    throw lab::UsageError(path + " sweeps " + keys +
                          ": gaitlab tune takes one experiment (its seeds come from the space's "
                          "`seeds`); put the swept keys in the space, or fix them with a file "
                          "that extends this one");
  }
  if (experiment.config.controller != "dqn" || !experiment.config.policy_from.empty()) {
    throw lab::UsageError(path +
                          ": gaitlab tune trains, and this experiment does not (controller " +
                          experiment.config.controller +
                          (experiment.config.policy_from.empty() ? "" : ", policy_from set") + ")");
  }
}

// Runs `python3 -m gaitlab.tune JOB` and waits for it; its exit code.
int RunStudyLoop(const std::string& job) {
#if !defined(GAITLAB_PYTHON_EXECUTABLE) || !defined(GAITLAB_PYTHON_DIR)
  (void)job;
  throw lab::UsageError(
      "this gaitlab was built without its Python module (configure with -DGAITLAB_PYTHON=ON): "
      "gaitlab tune runs Optuna there");
#else
  // Everything the child needs is made before fork: after it, only exec.
  std::string python_path = std::string("PYTHONPATH=") + GAITLAB_PYTHON_DIR;
  if (const char* old = std::getenv("PYTHONPATH"); old != nullptr && *old != '\0') {
    python_path += std::string(":") + old;
  }
  std::vector<char*> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0) env.push_back(*e);
  }
  env.push_back(python_path.data());
  env.push_back(nullptr);
  std::string python = GAITLAB_PYTHON_EXECUTABLE, dash_m = "-m", module = "gaitlab.tune";
  std::string job_arg = job;
  std::vector<char*> argv{python.data(), dash_m.data(), module.data(), job_arg.data(), nullptr};

  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("gaitlab tune: fork: ") + std::strerror(errno));
  if (pid == 0) {
    // A worker killed outright (kill -9) takes its study loop with it: the trial it ran is left
    // for the next worker's heartbeat check to mark failed, never finished by an orphan.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(1);
    execve(argv[0], argv.data(), env.data());
    const char* message = "error: gaitlab tune: cannot run the Python interpreter\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, message, std::strlen(message));
    _exit(1);
  }
  // Ctrl-C reaches the study loop too, which marks its trial failed and exits: wait for it.
  struct sigaction ignore {};
  struct sigaction old_int {};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGINT, &ignore, &old_int);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  sigaction(SIGINT, &old_int, nullptr);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  spdlog::error("gaitlab tune: the study loop ended by signal {}", WTERMSIG(status));
  return 1;
#endif
}

double NumberOr(const json& j, double otherwise = kNaN) {
  return j.is_number() ? j.get<double>() : otherwise;
}

// A parameter's value as YAML and table text: numbers in shortest round-trip form.
std::string ValueText(const json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string Fixed(double v, int decimals = 4) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "–";
}

struct Counts {
  int complete = 0, pruned = 0, failed = 0, running = 0;
  long long pruned_evaluations = 0;
  int full_evaluations = 0;  // evaluations of a trial that ran to the end (the most seen)
  double complete_s = 0.0, pruned_s = 0.0;
};

Counts CountTrials(const json& trials) {
  Counts c;
  for (const json& t : trials) {
    const std::string state = t.value("state", "");
    const double s = NumberOr(t["duration_s"], 0.0);
    if (state == "COMPLETE") {
      ++c.complete;
      c.complete_s += s;
      c.full_evaluations = std::max(c.full_evaluations, t.value("evaluations", 0));
    } else if (state == "PRUNED") {
      ++c.pruned;
      c.pruned_s += s;
      c.pruned_evaluations += t.value("evaluations", 0);
    } else if (state == "FAIL") {
      ++c.failed;
    } else {
      ++c.running;
    }
  }
  return c;
}

// best.yaml: the base experiment extended by the best trial's keys, nothing else.
fs::path WriteBest(const json& best, const TuneOptions& options, const std::string& study,
                   const fs::path& out, const lab::TuneSettings& settings) {
  const fs::path base = fs::relative(fs::absolute(options.experiment), fs::absolute(out));
  std::ostringstream y;
  y << "# The best trial of study " << study << " (gaitlab tune): trial " << best["number"]
    << ", objective " << ValueText(best["value"]) << " (the " << ObjectiveText(settings)
    << " over seeds";
  for (const int s : settings.seeds) y << " " << s;
  y << ").\n";
  y << "extends: " << base.string() << "\n";
  y << "name: " << study << "_best\n";
  for (const auto& [key, value] : best["params"].items())
    y << key << ": " << ValueText(value) << "\n";
  const fs::path file = out / "best.yaml";
  base::WriteFileAtomic(file, y.str());
  (void)lab::LoadExperiment(file.string(), {});  // it loads back, or that is a bug to report
  return file;
}

void WriteTrialsCsv(const json& trials, const std::vector<std::string>& keys,
                    const std::vector<int>& seeds, const fs::path& path) {
  std::vector<std::string> header{"number",      "state",      "value", "last_reported",
                                  "evaluations", "duration_s", "worker"};
  for (const std::string& k : keys) header.push_back(k);
  for (const int s : seeds) header.push_back("score_seed_" + std::to_string(s));
  render::CsvWriter csv(header);
  for (const json& t : trials) {
    csv.Row().Add(t.value("number", 0)).Add(t.value("state", "")).Add(NumberOr(t["value"]));
    csv.Add(NumberOr(t["last_reported"])).Add(t.value("evaluations", 0));
    csv.Add(NumberOr(t["duration_s"])).Add(t.value("worker", ""));
    for (const std::string& k : keys) {
      csv.Add(t["params"].contains(k) ? ValueText(t["params"][k]) : std::string());
    }
    for (const int s : seeds) {
      const std::string seed = std::to_string(s);
      csv.Add(t["scores"].contains(seed) ? NumberOr(t["scores"][seed]) : kNaN);
    }
  }
  csv.Write(path.string());
}

// The history and importance figures; the importance's absence, said in words, or "".
std::string DrawFigures(const json& trials, const json& importance, const fs::path& out,
                        const std::string& objective, const render::PlotStyle& style) {
  std::vector<render::TrialPoint> points;
  for (const json& t : trials) {
    const std::string state = t.value("state", "");
    if (state == "COMPLETE") points.push_back({t.value("number", 0), NumberOr(t["value"]), false});
    if (state == "PRUNED")
      points.push_back({t.value("number", 0), NumberOr(t["last_reported"]), true});
  }
  if (std::any_of(points.begin(), points.end(),
                  [](const render::TrialPoint& p) { return std::isfinite(p.value); })) {
    render::DrawOptimizationHistory(points, true, objective, (out / "history.png").string(), style);
  }
  if (!importance.contains("importance")) return importance.value("error", "not computed");
  std::vector<std::pair<double, std::string>> ranked;
  for (const auto& [key, v] : importance["importance"].items()) {
    ranked.push_back({v.get<double>(), key});
  }
  std::sort(ranked.rbegin(), ranked.rend());
  render::GroupedBars bars;
  bars.title = "Parameter importance (" + importance.value("evaluator", "") + ")";
  bars.x_label = "parameter";
  bars.y_label = "share of the objective's variance";
  bars.series = {"importance"};
  bars.per_seed = false;
  for (const auto& [v, key] : ranked) {
    bars.groups.push_back(key);
    bars.values.push_back({{v}});
  }
  render::DrawGroupedBars(bars, (out / "importance.png").string(), style);
  return "";
}

void WriteReport(const json& record, const lab::TuneSpace& space, const TuneOptions& options,
                 const fs::path& out, const std::string& study,
                 const std::string& importance_missing, const std::optional<fs::path>& best_file) {
  const json& trials = record["trials"];
  const Counts c = CountTrials(trials);
  const std::vector<int>& seeds = space.settings.seeds;
  std::ostringstream md;
  md << "# Study " << study << "\n\n";
  md << "`gaitlab tune " << options.experiment << " --space " << options.space << "`; storage "
     << record.value("storage", "") << ".\n\n";
  md << "Objective (maximised): the " << ObjectiveText(space.settings) << ", over tuning seeds";
  for (const int s : seeds) md << " " << s;
  md << "; sampler " << space.settings.sampler << ", pruner " << space.settings.pruner << ".\n\n";
  if (record.contains("baseline") && !record["baseline"].empty()) {
    md << "Each seed without the term (reward.torque_balance 0; validation, the policy kept):";
    for (const auto& [seed, b] : record["baseline"].items()) {
      md << fmt::format(" seed {} D₀ {} N·m, completion {}, rms {} mm;", seed,
                        Fixed(NumberOr(b["torque_diff_nm"]), 3),
                        Fixed(NumberOr(b["completion"]), 2), Fixed(NumberOr(b["rms_mm"]), 3));
    }
    md.seekp(-1, std::ios_base::cur);
    md << ".\n\n";
  }
  md << trials.size() << " trials: " << c.complete << " completed, " << c.pruned << " pruned, "
     << c.failed << " failed" << (c.running ? ", " + std::to_string(c.running) + " running" : "")
     << ".\n\n";
  if (c.complete > 0 && c.full_evaluations > 0) {
    const long long ran =
        static_cast<long long>(c.complete) * c.full_evaluations + c.pruned_evaluations;
    const long long without = static_cast<long long>(c.complete + c.pruned) * c.full_evaluations;
    const double mean_complete_s = c.complete_s / c.complete;
    md << fmt::format(
        "Pruning: {} of the {} greedy evaluations the completed and pruned trials would have run "
        "without it ({:.0f} % saved); trials took {:.0f} s, {:.0f} s less than {} trials of the "
        "completed ones' mean {:.1f} s.\n\n",
        ran, without, 100.0 * (without - ran) / without, c.complete_s + c.pruned_s,
        (c.complete + c.pruned) * mean_complete_s - (c.complete_s + c.pruned_s),
        c.complete + c.pruned, mean_complete_s);
  }
  if (best_file) {
    md << "Best: trial " << record["best"] << " → [" << best_file->filename().string() << "]("
       << best_file->filename().string() << ")";
    if (!options.no_final_run) md << ", run on report seeds in `" << study << "_best/`";
    md << ".\n\n";
  }
  std::vector<std::string> keys;
  for (const lab::TuneParam& p : space.params) keys.push_back(p.key);
  md << "| trial | state | objective |";
  for (const int s : seeds) md << " seed " << s << " |";
  md << " evaluations | s |";
  for (const std::string& k : keys) md << " " << k << " |";
  md << "\n|---|---|---|";
  for (std::size_t i = 0; i < seeds.size() + 2 + keys.size(); ++i) md << "---|";
  md << "\n";
  std::vector<const json*> sorted;
  for (const json& t : trials) sorted.push_back(&t);
  std::stable_sort(sorted.begin(), sorted.end(), [](const json* a, const json* b) {
    const double va = NumberOr((*a)["value"], -1e300), vb = NumberOr((*b)["value"], -1e300);
    return va > vb;
  });
  for (const json* t : sorted) {
    const std::string state = t->value("state", "");
    md << "| " << (*t)["number"] << " | " << state << " | "
       << (state == "PRUNED" ? "(" + Fixed(NumberOr((*t)["last_reported"])) + ")"
                             : Fixed(NumberOr((*t)["value"])))
       << " |";
    for (const int s : seeds) {
      const std::string seed = std::to_string(s);
      md << " " << ((*t)["scores"].contains(seed) ? Fixed(NumberOr((*t)["scores"][seed])) : "–")
         << " |";
    }
    md << " " << t->value("evaluations", 0) << " | " << Fixed(NumberOr((*t)["duration_s"]), 1)
       << " |";
    for (const std::string& k : keys) {
      md << " " << ((*t)["params"].contains(k) ? ValueText((*t)["params"][k]) : "–") << " |";
    }
    md << "\n";
  }
  md << "\nA pruned trial's objective is the last value it reported (the worst seed so far).\n\n";
  if (fs::exists(out / "history.png")) md << "![optimisation history](history.png)\n\n";
  if (importance_missing.empty()) {
    md << "![parameter importance](importance.png)\n";
  } else {
    md << "Parameter importance: not drawn (" << importance_missing << ").\n";
  }
  base::WriteFileAtomic(out / "report.md", md.str());
}

}  // namespace

int TuneCommand(const TuneOptions& options) {
  // Everything is checked before anything is written.
  const schema::Experiment<lab::ExperimentConfig> experiment =
      lab::LoadExperiment(options.experiment, {});
  CheckOneExperiment(experiment, options.experiment);
  const lab::TuneSpace space = lab::LoadTuneSpace(options.space, experiment.config);
  const std::string study = options.study.empty()
                                ? experiment.name + "_" + fs::path(options.space).stem().string()
                                : options.study;
  CheckStudyName(study);
  const fs::path out =
      options.out_dir.empty() ? fs::path("runs/tune") / study : fs::path(options.out_dir);
  const std::string storage = options.storage.empty()
                                  ? "sqlite:///" + fs::absolute(out / "study.db").string()
                                  : options.storage;
  CheckStorage(storage);

  fs::create_directories(out);
  json job{{"experiment", fs::absolute(options.experiment).string()},
           {"experiment_yaml", lab::EmitExperiment(experiment)},
           // What an experiment of no file resolves to: a key the tool gained after a study was
           // made may take its default on resume (python/gaitlab/tune.py, open_study).
           {"defaults_yaml", lab::ExperimentSchema().Emit(lab::ExperimentConfig{}, "", "", {})},
           {"space", lab::TuneSpaceJson(space)},
           {"heartbeat_s", space.settings.heartbeat_s},
           {"study", study},
           {"storage", storage},
           {"trials", options.trials},
           {"out", fs::absolute(out).string()}};
  spdlog::info("tune {}: study {} in {} ({} trials), folder {}", options.experiment, study,
               storage.rfind("sqlite", 0) == 0 ? storage : "PostgreSQL", options.trials,
               out.string());
  if (const int code = RunStudyLoop(job.dump()); code != 0) return code;

  // The report, from the study as the loop left it (every worker's trials).
  const json record = lab::ReadRunJson(out / "trials.json");
  const json importance = lab::ReadRunJson(out / "importance.json");
  std::vector<std::string> keys;
  for (const lab::TuneParam& p : space.params) keys.push_back(p.key);
  WriteTrialsCsv(record["trials"], keys, space.settings.seeds, out / "trials.csv");
  const std::string importance_missing =
      DrawFigures(record["trials"], importance, out, ObjectiveAxis(space.settings),
                  experiment.config.render.style);
  std::optional<fs::path> best_file;
  if (record["best"].is_number()) {
    const auto best = std::find_if(record["trials"].begin(), record["trials"].end(),
                                   [&](const json& t) { return t["number"] == record["best"]; });
    best_file = WriteBest(*best, options, study, out, space.settings);
  }
  WriteReport(record, space, options, out, study, importance_missing, best_file);
  std::cout << (out / "report.md").string() << "\n";
  if (!best_file || options.no_final_run) return 0;

  // The best trial on the report seeds, as any experiment runs.
  RunOptions run;
  run.experiment = best_file->string();
  run.out_dir = out.string();
  std::string seeds;
  for (const int s : space.settings.report_seeds)
    seeds += (seeds.empty() ? "" : ",") + std::to_string(s);
  run.sets = {"sweep.seed=[" + seeds + "]"};
  run.jobs = options.jobs;
  run.force = true;  // the best trial may have changed since the last report: run it again
  return RunCommand(run);
}

}  // namespace app
