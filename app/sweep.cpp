#include "app/sweep.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <iostream>
#include <map>
#include <thread>

#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app/lab/compare.h"
#include "app/lab/progress.h"
#include "app/lab/run_folder.h"
#include "app/lab/usage_error.h"
#include "base/files.h"
#include "hw/stop_signal.h"

#include "revision.h"

namespace app {
namespace {

namespace fs = std::filesystem;

/// The arguments of `gaitlab run` for one variant; --resume only where there is a run to resume.
std::vector<std::string> VariantArgs(RunOptions options, const std::string& variant,
                                     const fs::path& variant_dir) {
  options.resume = options.resume && fs::exists(variant_dir / "last.ckpt");
  std::vector<std::string> args = RunArgs(options);
  args.push_back("--variant");
  args.push_back(variant);
  return args;
}

/// Starts `gaitlab ARGS` with stdout and stderr into `log`. @throws std::runtime_error.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    std::vector<char*> argv;
    static char self[] = "gaitlab";
    argv.push_back(self);
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  return pid;
}

lab::CompareSpec SpecFromExperiment(const schema::Experiment<lab::ExperimentConfig>& experiment) {
  lab::CompareSpec spec;
  auto field = [&](const char* name) -> const schema::CompareField* {
    const auto it = experiment.compare.find(name);
    return it == experiment.compare.end() ? nullptr : &it->second;
  };
  const schema::Schema<lab::ExperimentConfig>& schema = lab::ExperimentSchema();
  auto check_key = [&](const std::string& key, const schema::CompareField& f) {
    if (key != "seed" && !schema.HasKey(key)) {
      const std::string hint = schema.Suggest(key);
      throw schema::ConfigError(
          f.file, f.line, "compare",
          "unknown key '" + key + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
  };
  if (const schema::CompareField* f = field("metrics")) spec.metrics = f->values;
  if (const schema::CompareField* f = field("metric")) spec.metrics = f->values;
  if (const schema::CompareField* f = field("by")) {
    for (const std::string& k : f->values) check_key(k, *f);
    spec.by = f->values;
  }
  if (const schema::CompareField* f = field("against")) {
    if (f->values.size() != 1)
      throw schema::ConfigError(f->file, f->line, "compare.against", "expected one key");
    check_key(f->values[0], *f);
    spec.against = f->values[0];
  }
  for (const auto& [name, f] : experiment.compare) {
    if (name != "metrics" && name != "metric" && name != "by" && name != "against") {
      throw schema::ConfigError(f.file, f.line, "compare." + name,
                                "unknown entry: expected metrics, by, against");
    }
  }
  return spec;
}

// sweep.json: what a quoted figure needs beside it — the command, the revision the binary was built
// from, when the sweep started and how long it took, and how many runs ended well.
void WriteSweepRecord(const fs::path& sweep_dir, const std::string& command,
                      std::time_t started_utc, double wall_s, int jobs, std::size_t runs,
                      const std::vector<std::string>& failed, bool interrupted) {
  char started[32];
  std::strftime(started, sizeof started, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&started_utc));
  nlohmann::json j;
  j["command"] = command;
  j["revision"] = GAITLAB_REVISION;
  j["gaitlab_version"] = GAITLAB_VERSION;
  j["started_utc"] = started;
  j["wall_s"] = wall_s;
  j["jobs"] = jobs;
  j["hardware_threads"] = std::thread::hardware_concurrency();
  j["runs"] = runs;
  j["failed"] = failed;
  j["interrupted"] = interrupted;
  base::WriteFileAtomic(sweep_dir / "sweep.json", j.dump(2) + "\n");
}

}  // namespace

int RunSweep(const schema::Experiment<lab::ExperimentConfig>& experiment,
             const RunOptions& options) {
  const lab::CompareSpec spec = SpecFromExperiment(experiment);
  const fs::path sweep_dir = fs::path(options.out_dir) / experiment.name;
  std::vector<schema::SweepVariant> variants = experiment.sweep;
  if (variants.empty()) variants.push_back({"default", {}});

  if (options.print_runs) {
    for (const schema::SweepVariant& v : variants) {
      std::cout << ShellCommand(VariantArgs(options, v.name, sweep_dir / v.name)) << "\n";
    }
    return 0;
  }
  if (options.variant) {
    for (const schema::SweepVariant& v : variants) {
      if (v.name != *options.variant) continue;
      const schema::Experiment<lab::ExperimentConfig> variant = lab::SweepMember(experiment, v);
      RunOptions fresh = options;
      fresh.resume = false;
      fresh.force = false;
      return RunSingle(variant, sweep_dir / v.name, options.resume, options.force,
                       options.no_figures,
                       ShellCommand(VariantArgs(fresh, v.name, sweep_dir / v.name)) + " --resume");
    }
    throw lab::UsageError("--variant '" + *options.variant + "': no such variant of " +
                          options.experiment + " (see --print-runs)");
  }

  // Every variant is validated (by the loader) before anything starts or is written, and no
  // variant's folder holds a run that this sweep would write over.
  if (!options.force) {
    for (const schema::SweepVariant& v : variants) {
      const fs::path dir = sweep_dir / v.name;
      if (lab::HoldsRun(dir) && !(options.resume && fs::exists(dir / "last.ckpt"))) {
        throw lab::UsageError(dir.string() +
                              " holds a run already: give --resume to continue the sweep, --force "
                              "to write over it, or another --out or name");
      }
    }
  }
  fs::create_directories(sweep_dir);
  const auto started = std::chrono::steady_clock::now();
  const std::time_t started_utc = std::time(nullptr);
  const int jobs =
      options.jobs > 0 ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
  spdlog::info("sweep {}: {} runs, {} at a time, into {}", experiment.name, variants.size(), jobs,
               sweep_dir.string());
  std::map<pid_t, std::string> running;
  std::vector<std::string> failed;
  std::size_t next = 0;
  std::size_t done = 0;
  // SIGINT or SIGTERM: no new runs start, the running ones end their attempt and write last.ckpt.
  hw::InstallStopSignalHandlers();
  bool stopping = false;
  lab::Progress progress("sweep", static_cast<long long>(variants.size()), "runs");
  while (done < next || (!stopping && next < variants.size())) {
    while (!stopping && next < variants.size() && static_cast<int>(running.size()) < jobs) {
      const schema::SweepVariant& v = variants[next++];
      const fs::path log = sweep_dir / ("." + v.name + ".out");
      running[Spawn(VariantArgs(options, v.name, sweep_dir / v.name), log)] = v.name;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (!stopping && hw::StopRequested().load()) {
      // A terminal's Ctrl-C reaches the children too; a SIGTERM to this process alone does not.
      stopping = true;
      for (const auto& child : running) kill(child.first, SIGTERM);
      spdlog::warn("sweep interrupted: waiting for {} running runs to write last.ckpt",
                   running.size());
    }
    if (pid < 0 && errno == EINTR) continue;
    if (pid < 0) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    ++done;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) {
      failed.push_back(it->second);
      spdlog::error("run {} failed (exit {}): see {}", it->second,
                    WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                    (sweep_dir / ("." + it->second + ".out")).string());
    }
    running.erase(it);
    progress.Update(static_cast<long long>(done), fmt::format("{} failed", failed.size()));
  }
  progress.Finish(static_cast<long long>(done), fmt::format("{} failed", failed.size()));

  std::vector<fs::path> dirs;
  for (const schema::SweepVariant& v : variants) {
    if (fs::exists(sweep_dir / v.name / "summary.json")) dirs.push_back(sweep_dir / v.name);
  }
  if (!dirs.empty())
    lab::WriteComparison(lab::ReadRuns(dirs, spec), spec, sweep_dir, options.no_figures);
  WriteSweepRecord(
      sweep_dir, ShellCommand(RunArgs(options)), started_utc,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), jobs,
      variants.size(), failed, stopping);
  if (stopping) {
    RunOptions resume = options;
    resume.resume = true;
    spdlog::warn("sweep interrupted after {} of {} runs; continue with: {}", done, variants.size(),
                 ShellCommand(RunArgs(resume)));
  }
  return failed.empty() && !stopping ? 0 : 1;
}

}  // namespace app
