// gaitlab: teach a three-link limb to track a walking gait with a DQN, and drive the real limb with
// it. The only place where exceptions become messages and exit codes (docs/design.md §9).

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "app/compare_command.h"
#include "app/hw_commands.h"
#include "app/lab/run_folder.h"
#include "app/lab/usage_error.h"
#include "app/live/live_options.h"
#include "app/live/view_server.h"
#include "app/pose_command.h"
#include "app/run_command.h"
#include "app/schema/config_schema.h"
#include "app/tune_command.h"
#include "app/view_command.h"

namespace {

constexpr int kExitRunFailure = 1;
constexpr int kExitUsage = 2;

constexpr const char* kDescription =
    "gaitlab: a three-link robot limb (J1 hip, J2 knee, J3 ankle) learns to track a walking gait "
    "with a\n"
    "Deep Q-Network, in a Box2D simulation or on the real limb over CAN.\n"
    "Experiments are YAML files (see `gaitlab run --list-keys`); every run leaves a folder of "
    "logs,\n"
    "metrics (summary.json), checkpoints and figures.\n"
    "Exit codes: 0 done, 1 a failure at run time, 2 bad usage or config.";

void AddSet(CLI::App* cmd, std::vector<std::string>* sets) {
  cmd->add_option(
         "--set", *sets,
         "Override an experiment key, KEY=VALUE (VALUE is YAML: --set dqn.hidden=[128,128]); "
         "repeatable")
      ->type_name("KEY=VALUE");
}

/// Bad usage or config (a file, a flag, a key; modules' config checks and URI parsers throw
/// invalid_argument) exits 2; anything else is a failure at run time.
int ExitCodeOf(const std::exception& e) {
  const bool usage = dynamic_cast<const app::schema::ConfigError*>(&e) != nullptr ||
                     dynamic_cast<const app::lab::UsageError*>(&e) != nullptr ||
                     dynamic_cast<const std::invalid_argument*>(&e) != nullptr;
  return usage ? kExitUsage : kExitRunFailure;
}

void AddRunDir(CLI::App* cmd, std::string* run_dir, const std::string& doc) {
  cmd->add_option("run_dir", *run_dir, doc)->required()->check(CLI::ExistingDirectory);
}

void AddBus(CLI::App* cmd, std::string* bus) {
  cmd->add_option("--bus", *bus, "Bus URI: socketcan:IFNAME or udp:LOCAL_PORT@HOST:REMOTE_PORT")
      ->required();
}

void AddLive(CLI::App* cmd, app::live::LiveOptions* live) {
  cmd->add_option("--live", live->port,
                  "Serve a live page of the run on http://127.0.0.1:PORT/ (default port " +
                      std::to_string(app::live::kDefaultLivePort) +
                      " or the next free one; 0: any)")
      ->expected(0, 1)
      ->type_name("[PORT]");
  cmd->add_option("--live-bind", live->bind,
                  "Listen on this IPv4 address instead of 127.0.0.1 (with a warning: others may "
                  "reach the page)")
      ->type_name("ADDR");
}

// The error that ends the command: on the console, and into the run folder's log.txt once one is
// logged to (a disk-full error of a run then stays on record beside the run).
void ReportError(const std::string& message) {
  std::cerr << "error: " << message << "\n";
  app::lab::LogErrorToRunFolder(message);
}

// The subcommand the command line chose, or the top-level app.
const CLI::App* Chosen(const CLI::App& cli) {
  for (const CLI::App* sub : cli.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->parsed()) return sub;
  }
  return &cli;
}

// The long flag of `app` nearest to `flag` (at most two edits), or "".
std::string NearestFlag(const CLI::App& app, const std::string& flag) {
  std::string best;
  int best_distance = 3;
  for (const CLI::Option* option : app.get_options()) {
    for (const std::string& name : option->get_lnames()) {
      const int d = app::schema::EditDistance(flag, "--" + name);
      if (d < best_distance) {
        best_distance = d;
        best = "--" + name;
      }
    }
  }
  return best;
}

// A command-line mistake as one line: the command, what was wrong (the unknown flag and the one
// it is near), and where the help is. Only --help prints the help.
std::string UsageLine(const CLI::App& cli, const CLI::ParseError& e) {
  const CLI::App* app = Chosen(cli);
  const std::string command = app == &cli ? "gaitlab" : "gaitlab " + app->get_name();
  std::string what = e.what();
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    const std::vector<std::string> extras = cli.remaining(true);
    const auto flag = std::find_if(extras.begin(), extras.end(),
                                   [](const std::string& a) { return a.rfind('-', 0) == 0; });
    if (flag != extras.end()) {
      const std::string name = flag->substr(0, flag->find('='));
      const std::string near = NearestFlag(*app, name);
      what =
          "unknown flag '" + name + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)");
    } else if (!extras.empty()) {
      what = "unexpected argument '" + extras.front() + "'";
    }
  }
  return command + ": " + what + "; see " + command + " --help";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli(kDescription, "gaitlab");
  cli.set_version_flag("--version", std::string("gaitlab ") + GAITLAB_VERSION);
  cli.require_subcommand(1);

  app::RunOptions run;
  CLI::App* run_cmd = cli.add_subcommand(
      "run",
      "Train (or, for controller: ik, just evaluate) an experiment and write its run folder");
  run_cmd->add_option("experiment", run.experiment, "Experiment file (YAML)")
      ->type_name("EXPERIMENT.yaml");
  run_cmd->add_option("--out", run.out_dir, "Parent folder of the run folders")
      ->capture_default_str();
  run_cmd->add_option("--seed", run.seed, "Override the experiment's seed (the seed key)")
      ->type_name("N");
  AddSet(run_cmd, &run.sets);
  run_cmd->add_option("--jobs", run.jobs, "Parallel runs for a sweep (0: number of cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  run_cmd->add_flag(
      "--resume", run.resume,
      "Continue an interrupted run from its last.ckpt (the same experiment and keys)");
  run_cmd->add_flag("--force", run.force,
                    "Write over a run folder that holds a run (without it, such a run is refused)");
  run_cmd->add_flag("--no-figures", run.no_figures, "Skip the figures and the video");
  run_cmd->footer(
      "SIGINT, SIGTERM or STOP on the live page interrupt a run: in training after the attempt "
      "(last.ckpt written; --resume continues), in the final evaluation or the figures at once "
      "(summary.json then says which figures were not drawn).\n"
      "Exit codes: 0 done; 1 a failure or interrupted; 2 bad usage or config, nothing trained.");
  run_cmd->add_flag("--list-keys", run.list_keys,
                    "Print every experiment key with its default, unit and range, then exit");
  run_cmd->add_flag("--list-keys-markdown", run.list_keys_markdown,
                    "Print the key table as Markdown (docs/experiment-files.md), then exit");
  run_cmd->add_option("--variant", run.variant,
                      "Run only this variant of the sweep (names from --print-runs)");
  run_cmd->add_flag(
      "--print-runs", run.print_runs,
      "Print one `gaitlab run` command per sweep variant (for GNU parallel or Slurm), then exit");
  AddLive(run_cmd, &run.live);

  app::EvalOptions eval;
  CLI::App* eval_cmd =
      cli.add_subcommand("eval", "Evaluate a trained policy again and redraw its figures");
  AddRunDir(eval_cmd, &eval.run_dir, "Run folder");
  eval_cmd
      ->add_option("--cycles", eval.cycles, "Evaluation cycles (default: the run's eval.cycles)")
      ->check(CLI::PositiveNumber);
  AddSet(eval_cmd, &eval.sets);
  eval_cmd->add_flag("--no-figures", eval.no_figures, "Skip the figures and the video");
  eval_cmd->add_flag("--suite", eval.suite,
                     "Run the test suite (eval.suite, or the default conditions) for the best and "
                     "the last policy: suite.md, suite.csv and suite.* in summary.json");
  AddLive(eval_cmd, &eval.live);

  app::CompareOptions compare;
  CLI::App* compare_cmd = cli.add_subcommand(
      "compare",
      "Tables and plots across run folders: the mean over seeds ± its 95 % confidence "
      "interval, learning curves and the performance profile; warns when the runs differ in "
      "keys other than --by and --against");
  compare_cmd->add_option("run_dirs", compare.run_dirs, "Run folders (or sweep folders)")
      ->required()
      ->check(CLI::ExistingDirectory);
  compare_cmd->add_option("--out", compare.out_dir,
                          "Where to write table.* and plots (default: .)");
  compare_cmd->add_option(
      "--metric", compare.metrics,
      "Metrics of summary.json to tabulate (repeatable; default: the main ones)");
  compare_cmd->add_option("--by", compare.by, "Config keys to group by (repeatable)");
  compare_cmd->add_option("--against", compare.against,
                          "Config key whose two values give the relative change column");
  compare_cmd->add_flag("--no-figures", compare.no_figures, "Skip the comparison plots");

  app::PoseOptions pose;
  CLI::App* pose_cmd = cli.add_subcommand(
      "pose", "Hold a pose in the simulation until settled; print endpoint and torques as JSON");
  pose_cmd
      ->add_option("experiment", pose.experiment,
                   "Experiment file for the limb (default: defaults)")
      ->type_name("EXPERIMENT.yaml");
  pose_cmd->add_option("--q-deg", pose.q_deg, "Joint angles q1,q2,q3 in degrees")
      ->required()
      ->type_name("A,B,C");
  pose_cmd->add_option("--load-kg", pose.load_kg,
                       "Payload at the endpoint, kg (overrides load.mass_kg)");
  AddSet(pose_cmd, &pose.sets);

  app::EmulateOptions emulate;
  CLI::App* emulate_cmd = cli.add_subcommand(
      "emulate",
      "Serve the simulated limb as three motors on a bus, speaking real.protocol (MIT, or ODrive "
      "CANSimple with --set real.protocol=odrive), for tests and dry runs");
  emulate_cmd->add_option("experiment", emulate.experiment, "Experiment file")->required();
  AddBus(emulate_cmd, &emulate.bus);
  emulate_cmd->add_option("--drop", emulate.drop,
                          "Probability of dropping a frame (sets emulator.drop_probability)");
  emulate_cmd->add_option("--delay-ms", emulate.delay_ms,
                          "Delay of every reply, ms (sets emulator.delay_ms)");
  emulate_cmd->add_option("--garble", emulate.garble,
                          "Probability of garbling a reply (sets emulator.garble_probability)");
  emulate_cmd->add_option("--silent-after", emulate.silent_after_s,
                          "Stop answering after S seconds (sets emulator.silent_after_s)");
  emulate_cmd
      ->add_option("--duration", emulate.duration_s, "Exit after S seconds (default: until SIGINT)")
      ->check(CLI::PositiveNumber);
  emulate_cmd
      ->add_option("--can-log", emulate.can_log,
                   "Log every frame received and sent to FILE (candump's log format)")
      ->type_name("FILE");
  AddSet(emulate_cmd, &emulate.sets);
  AddLive(emulate_cmd, &emulate.live);

  app::RealOptions real;
  CLI::App* real_cmd =
      cli.add_subcommand("real", "Drive the real limb over CAN with a run's trained policy");
  AddRunDir(real_cmd, &real.run_dir, "Run folder with policy.ckpt");
  AddBus(real_cmd, &real.bus);
  real_cmd->add_flag("--dry-run", real.dry_run,
                     "Send nothing; print the frames that would be sent (candump's log format)");
  real_cmd->add_flag("--step", real.step, "Wait for Enter before each control step");
  real_cmd->add_option("--cycles", real.cycles, "Gait cycles to run")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  real_cmd->add_option(
      "--out", real.out_dir,
      "Run folder for the real run's logs (default: RUN_DIR/real, or real-2, real-3, "
      "... when that holds a run: every real run is kept)");
  AddSet(real_cmd, &real.sets);
  AddLive(real_cmd, &real.live);
  real_cmd->footer(
      "While it runs, q and Enter stop the limb (as STOP on the live page does).\n"
      "Exit codes: 0 the cycles ran; 1 the limb stopped (a stop condition, SIGINT or SIGTERM) or "
      "a failure; 2 bad usage or config, nothing sent; " +
      std::to_string(app::lab::kExitStoppedOnRequest) +
      " stopped on request (q, or STOP on the live page).");

  app::TuneOptions tune;
  CLI::App* tune_cmd = cli.add_subcommand(
      "tune",
      "Choose an experiment's keys by search, on Optuna: each trial trains the experiment on the "
      "space's tuning seeds (1-3 by default; never a report seed) and scores the worst seed's "
      "validation score, the one the trainer keeps its best policy by; a pruner stops hopeless "
      "trials at their evaluations. Workers started with the same command share one study, on "
      "one machine (SQLite, the default) or many (--storage postgresql://...). The study folder "
      "gets trials.csv, report.md, history and importance figures, best.yaml (extends "
      "EXPERIMENT, sets only the chosen keys) and its run on the report seeds. A killed worker's "
      "trial is marked failed and the same command resumes the study. docs/tuning.md");
  tune_cmd->add_option("experiment", tune.experiment, "Experiment file to tune (YAML)")
      ->required()
      ->type_name("EXPERIMENT.yaml");
  tune_cmd
      ->add_option("--space", tune.space,
                   "Search space: keys with a distribution each (uniform, log_uniform, int, "
                   "categorical), seeds, sampler, pruner (docs/tuning.md; experiments/tune/)")
      ->required()
      ->type_name("SPACE.yaml");
  tune_cmd
      ->add_option("--trials", tune.trials,
                   "Trials the study holds when this worker stops (failed ones not counted; "
                   "0: only write the report)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  tune_cmd
      ->add_option("--storage", tune.storage,
                   "Optuna storage URL: sqlite:///PATH, or postgresql://USER@HOST:PORT/DB for "
                   "workers on many machines (default: sqlite:///OUT/study.db)")
      ->type_name("URL");
  tune_cmd
      ->add_option("--study", tune.study,
                   "Study name in the storage (default: EXPERIMENT-NAME_SPACE-STEM); a study of "
                   "that name made with another space or experiment is refused")
      ->type_name("NAME");
  tune_cmd->add_option("--out", tune.out_dir, "Study folder (default: runs/tune/STUDY)")
      ->type_name("DIR");
  tune_cmd->add_flag("--no-final-run", tune.no_final_run,
                     "Skip the run of best.yaml on the report seeds (a job array's workers; "
                     "`--trials 0` afterwards reports and runs it)");
  tune_cmd
      ->add_option("--jobs", tune.jobs,
                   "Parallel runs of the final run on the report seeds (0: number of cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();

  app::ViewOptions view;
  CLI::App* view_cmd = cli.add_subcommand(
      "view",
      "Browse run folders in a browser: pick runs, overlay their learning curves and evaluation "
      "cycles, read values under the pointer, smooth; see each run's figures, summary and config "
      "diff. Serves http://127.0.0.1:PORT/ (loopback only) and prints the URL; runs still being "
      "written are re-read whenever the page asks. Ctrl-C ends it");
  view_cmd
      ->add_option("RUNS_DIR", view.runs_dirs,
                   "Run folders, or folders with run folders below them (runs/, a sweep)")
      ->required()
      ->type_name("RUNS_DIR...");
  view_cmd
      ->add_option("--port", view.port,
                   "Listen on this port (default " + std::to_string(app::live::kDefaultViewPort) +
                       " or the next free one; 0: any free port)")
      ->type_name("PORT");
  view_cmd
      ->add_option("--live-port", view.live_ports,
                   "Show the run that a `--live` page on 127.0.0.1:PORT serves beside the others, "
                   "every attempt as it ends (repeatable)")
      ->type_name("PORT")
      ->check(CLI::Range(1, 65535));

  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << UsageLine(cli, e) << "\n";
    return kExitUsage;
  }

  try {
    if (run_cmd->parsed()) {
      if (run.experiment.empty() && run.live.port && !run.live.port->empty() &&
          run.live.port->find_first_not_of("0123456789") != std::string::npos) {
        // `gaitlab run --live tiny.yaml`: --live took the experiment for its PORT.
        throw app::lab::UsageError("--live took '" + *run.live.port +
                                   "' for its PORT: put --live after the experiment (gaitlab run " +
                                   *run.live.port + " --live), or write --live=PORT");
      }
      if (run.experiment.empty() && !run.list_keys && !run.list_keys_markdown) {
        throw app::lab::UsageError(
            "gaitlab run: an EXPERIMENT.yaml is required (see gaitlab run --help)");
      }
      return app::RunCommand(run);
    }
    if (eval_cmd->parsed()) return app::EvalCommand(eval);
    if (compare_cmd->parsed()) return app::CompareCommand(compare);
    if (pose_cmd->parsed()) return app::PoseCommand(pose);
    if (emulate_cmd->parsed()) return app::EmulateCommand(emulate);
    if (real_cmd->parsed()) return app::RealCommand(real);
    if (view_cmd->parsed()) return app::ViewCommand(view);
    if (tune_cmd->parsed()) return app::TuneCommand(tune);
  } catch (const std::bad_alloc&) {
    ReportError("out of memory (see dqn.replay_capacity, eval.cycles and the sweep's size)");
    return kExitRunFailure;
  } catch (const std::exception& e) {
    ReportError(e.what());
    return ExitCodeOf(e);
  }
  return kExitUsage;
}
