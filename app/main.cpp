// gaitlab: teach a three-link limb to track a walking gait with a DQN, and drive the real limb with
// it. The only place where exceptions become messages and exit codes (docs/design.md §9).

#include <cstdio>
#include <exception>
#include <iostream>
#include <new>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "app/compare_command.h"
#include "app/hw_commands.h"
#include "app/lab/usage_error.h"
#include "app/live/live_options.h"
#include "app/pose_command.h"
#include "app/run_command.h"
#include "app/schema/config_schema.h"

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli(kDescription, "gaitlab");
  cli.set_version_flag("--version", std::string("gaitlab ") + GAITLAB_VERSION);
  cli.require_subcommand(1);
  cli.failure_message(CLI::FailureMessage::help);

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
  run_cmd->add_flag("--resume", run.resume, "Continue an interrupted run from its last.ckpt");
  run_cmd->add_flag("--no-figures", run.no_figures, "Skip the figures and the video");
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
  CLI::App* compare_cmd =
      cli.add_subcommand("compare", "Tables and plots across run folders (mean ± sd over seeds)");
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
      "Serve the simulated limb as three MIT-protocol motors on a bus (for tests and dry runs)");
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
  real_cmd->add_option("--out", real.out_dir,
                       "Run folder for the real run's logs (default: RUN_DIR/real)");
  AddSet(real_cmd, &real.sets);
  AddLive(real_cmd, &real.live);

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }

  try {
    if (run_cmd->parsed()) {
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
  } catch (const std::bad_alloc&) {
    std::cerr
        << "error: out of memory (see dqn.replay_capacity, eval.cycles and the sweep's size)\n";
    return kExitRunFailure;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return ExitCodeOf(e);
  }
  return kExitUsage;
}
