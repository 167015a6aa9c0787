#pragma once
/// The experiment file's root: one section per module's config struct (DESIGN §5), mapped key by
/// key in experiment.cpp. The defaults here are the keys' defaults; `gaitlab run --list-keys`
/// prints them.

#include <cstdint>
#include <string>
#include <vector>

#include "agent/dqn_config.h"
#include "app/config_schema.h"
#include "hw/can_limb.h"
#include "hw/motor_emulator.h"
#include "render/figures.h"
#include "sim2d/limb_config.h"
#include "sim2d/sim_limb.h"
#include "sim2d/task_config.h"

namespace app {

/// The training budget and bookkeeping (`train` section).
struct TrainConfig {
  /// Attempts (gait cycles tried) at most. Range [0, 1e7].
  int max_attempts = 3600;
  /// Environment steps at most, across attempts. Range [1, 1e10].
  std::int64_t max_steps = 2'000'000;
  /// Wall-clock budget, s; 0 = none. Range [0, 1e6].
  double max_wall_s = 0.0;
  /// Converged = the first attempt after which this many attempts in a row complete. Range [1,
  /// 1e5].
  int converge_window = 20;
  /// Stop training once converged and a greedy evaluation has completed every cycle.
  bool stop_when_solved = false;
  /// A greedy evaluation every this many attempts keeps the best policy (policy.ckpt); 0 = never
  /// (the last policy is the best). Range [0, 1e6].
  int eval_every_attempts = 50;
  /// Cycles of each greedy evaluation during training. Range [1, 1000].
  int eval_cycles = 10;
  /// last.ckpt (for --resume) every this many attempts. Range [1, 1e6].
  int checkpoint_every_attempts = 100;
  /// Keep the replay memory in last.ckpt, so --resume continues exactly (larger file).
  bool checkpoint_replay = true;
};

/// The final greedy evaluation (`eval` section).
struct EvalConfig {
  /// Evaluation cycles, chained without a reset while they complete. Range [1, 100000].
  int cycles = 10;
  /// Added to the experiment seed for the evaluation's own generator (ramp draws). Range any.
  std::uint64_t seed_offset = 1000;
};

/// What a run writes besides its numbers (`output` section).
struct OutputConfig {
  /// Draw the figures of figures/ (and the video, unless render.video is false).
  bool figures = true;
  /// Write eval.csv rows (and so the figures) for the first this many evaluation cycles; the
  /// metrics use every cycle. Range [1, 100000].
  int eval_log_cycles = 3;
};

/// The real limb's motors as the experiment file lists them (`real` section): one entry per joint
/// J1, J2, J3. The rest of the `real` section binds straight to hw::CanLimbConfig.
struct RealJointsConfig {
  /// CAN id of each joint's motor. Each in [1, 255], distinct.
  std::vector<int> can_id{1, 2, 3};
  /// +1 when the motor turns the joint counter-clockwise, −1 when clockwise.
  std::vector<int> direction{1, 1, 1};
  /// Motor angle per joint angle (a reduction after the motor's own gearbox). Each in [0.01, 1000].
  std::array<double, 3> gear_ratio{1.0, 1.0, 1.0};
  /// Joint angle at which each motor reads zero, rad. Each in [-2π, 2π].
  std::array<double, 3> zero_offset_rad{0.0, 0.0, 0.0};
  /// Soft joint limits, degrees: never commanded past. Each in [-180, 180].
  std::array<double, 3> soft_lower_deg{-85.0, -160.0, -115.0};
  std::array<double, 3> soft_upper_deg{115.0, 0.0, 115.0};
  /// CAN id the motors reply to. Range [0, 2047].
  int master_can_id = 0;
  /// The motors' fixed-point ranges (every joint the same model; AK80-9 by default).
  hw::MotorModel motor;
};

struct ExperimentConfig {
  /// Seed of every generator of the run (each component derives its own). Range any.
  std::uint64_t seed = 1;
  /// `dqn`: learn a policy; `ik`: the damped-least-squares IK baseline (no training).
  std::string controller = "dqn";
  /// For controller dqn: a run folder whose policy.ckpt is evaluated instead of training (the
  /// policy trained on one gait applied to another); `{seed}` in it is replaced by the seed. Empty:
  /// train.
  std::string policy_from;
  sim2d::LimbConfig limb;
  sim2d::LoadConfig load;
  sim2d::TerrainConfig terrain;
  sim2d::SimConfig sim;
  sim2d::TaskConfig task;
  sim2d::IkConfig ik;
  agent::DqnConfig dqn;
  TrainConfig train;
  EvalConfig eval;
  OutputConfig output;
  /// The figures' options (render.control_period_s is not a key: it is sim.control_period_s).
  render::RunFigureOptions render;
  /// The real limb on the CAN bus (joints, limb, load and period are filled from the sections
  /// above).
  hw::CanLimbConfig real;
  RealJointsConfig real_joints;
  /// The motor emulator of `gaitlab emulate` (faults come from its command line).
  hw::EmulatorConfig emulator;
};

/// The CanLimb configuration of `config`: the real section with this experiment's limb, load,
/// gravity and control period. @throws std::invalid_argument naming the `real.*` key.
hw::CanLimbConfig MakeCanLimbConfig(const ExperimentConfig& config);
/// The emulator configuration of `config` (its motors are those of the real section).
hw::EmulatorConfig MakeEmulatorConfig(const ExperimentConfig& config);

/// The one schema of every key (the loader, --list-keys and docs/experiment-files.md all read it).
const Schema<ExperimentConfig>& ExperimentSchema();

/// Loads and validates an experiment file with `--set` overrides. @throws ConfigError.
Experiment<ExperimentConfig> LoadExperiment(const std::string& path,
                                            const std::vector<std::string>& overrides);

/// Loads `experiment` with `sets` (KEY=VALUE), or the defaults with `sets` applied when
/// `experiment` is empty. @throws ConfigError, UsageError.
ExperimentConfig LoadConfigOrDefaults(const std::string& experiment,
                                      const std::vector<std::string>& sets);

/// The resolved config as YAML (config.yaml of a run).
std::string EmitExperiment(const ExperimentConfig& config, const std::string& name,
                           const std::string& description);

/// Derives a component's seed from the experiment seed (SplitMix64 of seed and stream).
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream);

}  // namespace app
