#pragma once
/// `gaitlab real` (docs/design.md §8): a trained policy on a limb over CAN, in steps that a test
/// can drive one at a time without a process, as the command does:
///
///     RealRun run(options);  // loads and checks all that can be refused: nothing written or sent
///     run.BuildBusStack();   // the bus (or the dry run's emulated motors), the run folder, the
///                            // frame log, the live page, the limb and its task
///     run.Start();           // motor mode on every motor
///     run.RunCycles();       // homing and the policy's cycles; a stop is kept, not thrown
///     run.WriteSummary();    // summary.json, once
///     int exit_code = run.Finish();  // figures; 0, 1 when the limb stopped, 3 on request
///
/// A LimbStopped (a stop condition, SIGINT) is caught by the step it happens in, logged and kept:
/// the motors are out of motor mode already and the later steps only record what happened. Any
/// other exception goes on to the caller, as the command's error; the limb's destructor stops the
/// motors.

#include <atomic>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include "app/lab/evaluate.h"
#include "app/lab/experiment.h"
#include "app/lab/real_options.h"
#include "app/lab/run_folder.h"
#include "app/schema/config_schema.h"
#include "hw/can_limb.h"
#include "hw/emulator_config.h"
#include "sim2d/limb.h"

namespace app::live {
class LiveServer;
}  // namespace app::live
namespace hw {
class CanLog;
class DryRunBus;
class LoggingBus;
}  // namespace hw
namespace sim2d {
class Plant;
class TrackingEnv;
}  // namespace sim2d

namespace app::lab {

/// Where a RealRun's console-side I/O goes: the dry run's frames, and the lines typed: `q` stops
/// the limb, and under --step any other line releases a step.
struct RealRunIo {
  int dry_run_frames_fd = STDOUT_FILENO;
  int step_lines_fd = STDIN_FILENO;
};

class RealRun {
 public:
  /// Loads RUN/config.yaml (with the --set overrides) and the policy, and checks that they fit
  /// each other and a real limb; parses the bus URI; picks the output folder (--out, refused when
  /// it holds a run, else the first of RUN/real, RUN/real-2, ... that holds none).
  /// @throws schema::ConfigError, UsageError.
  explicit RealRun(const RealOptions& options, const RealRunIo& io = {});
  ~RealRun();
  RealRun(const RealRun&) = delete;
  RealRun& operator=(const RealRun&) = delete;

  /// Opens the bus (a dry run: motors emulated on the simulated limb, every frame sent printed
  /// in candump's log format), creates and locks the output folder (RunFolderLock) with its log,
  /// config.yaml and can.log,
  /// serves the live page, installs the stop and crash handlers and builds the limb and its task.
  /// Under --step a reader of step_lines_fd runs from here to the run's end.
  void BuildBusStack();
  /// Enters motor mode (CanLimb::Start). A stop is kept.
  void Start();
  /// Homes and runs the policy for the cycles asked, writing eval.csv and gait.csv (those of the
  /// steps run, when the limb stopped). The limb stops as soon as the last cycle ends. A stop is
  /// kept. Does nothing after a stop.
  void RunCycles();
  /// Writes summary.json: the evaluation, or what ran before the stop and the stop; the limb's
  /// timing, temperatures and frame log either way.
  void WriteSummary();
  /// Draws the figures (output.figures, after a completed run) and says whether the frame log
  /// lost frames. Returns the command's exit code: 0, 1 when the limb stopped, or
  /// kExitStoppedOnRequest when the user stopped it.
  int Finish();

  const std::filesystem::path& out_dir() const { return out_dir_; }
  const hw::CanLimb& limb() const { return *limb_; }
  /// The stop, once the limb stopped.
  const std::optional<hw::LimbStopped>& stop() const { return stop_; }
  const std::optional<EvalMetrics>& metrics() const { return metrics_; }

 private:
  class LineReader;

  nlohmann::json LimbSummary() const;
  // Logs the stop (console, log.txt, the live page) and keeps it.
  void KeepStop(const hw::LimbStopped& stop);
  // Runs `step` of the run; an exception other than a stop goes to log.txt and the live page on
  // its way to the caller.
  template <class Step>
  void Guarded(Step&& step);

  // First: the live page and the stdin reader release steps through it until they are gone.
  std::atomic<bool> step_release_{false};
  RealOptions options_;
  RealRunIo io_;
  schema::Experiment<ExperimentConfig> experiment_;
  LoadedController controller_;
  std::string interface_name_;
  std::filesystem::path out_dir_;
  // Held from the folder's creation to the run's end: no second writer meanwhile.
  std::unique_ptr<RunFolderLock> lock_;
  std::unique_ptr<live::LiveServer> live_;
  std::unique_ptr<hw::CanLog> printed_;
  std::unique_ptr<sim2d::Plant> dry_sim_;
  const hw::DryRunBus* dry_bus_ = nullptr;  // a dry run's, owned by logged_
  std::unique_ptr<hw::CanLog> can_log_;
  std::unique_ptr<hw::LoggingBus> logged_;
  std::unique_ptr<hw::CanLimb> limb_;
  std::unique_ptr<sim2d::TrackingEnv> env_;
  std::unique_ptr<LineReader> step_lines_;
  nlohmann::json extra_;
  // How far the run got, for the summary of a stop.
  long long steps_ = 0;
  int ended_cycles_ = 0;
  int completed_cycles_ = 0;
  std::optional<EvalMetrics> metrics_;
  std::optional<hw::LimbStopped> stop_;
};

// Shared with `gaitlab emulate`.

/// The emulator of `config`, its fault generator seeded from the experiment's seed.
hw::EmulatorConfig EmulatorOf(const ExperimentConfig& config);
/// A real limb runs at [1, 100] ms: a shorter simulated period is fine, not on the bus.
/// @throws schema::ConfigError naming `file` and sim.control_period_s.
void RequireRealControlPeriod(const ExperimentConfig& config, const std::string& file);
/// The interface column of a frame log: the socketcan: interface, else can0 (a udp: bus reaches
/// the robot's interface through cannelloni, whose -I names it there).
std::string LogInterfaceName(const std::string& bus_uri);
/// The simulated limb emulated motors turn: the experiment's engine (sim.engine), limb, load and
/// motors (on MotorWire), ticking at the simulation's sub-step, posed at the home posture.
std::unique_ptr<sim2d::Plant> EmulatedLimb(const ExperimentConfig& config);

}  // namespace app::lab
