#pragma once
/// The experiment file's root (docs/design.md §7): one section per module's config struct. Every
/// key is declared once, in its struct's Describe (base/fields.h); ExperimentConfig::Describe
/// places the sections. `gaitlab run --list-keys` prints them all.

#include <cstdint>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "agent/dqn_config.h"
#include "app/schema/config_schema.h"
#include "base/fields.h"
#include "hw/can_limb_config.h"
#include "hw/emulator_config.h"
#include "render/run_figures.h"
#include "sim2d/engines/engine_config.h"
#include "sim2d/limb_config.h"
#include "sim2d/motor.h"
#include "sim2d/sim_config.h"
#include "sim2d/task_config.h"

namespace app::lab {

/// The largest eval.seed_offset and seed stream index (RunSeed).
inline constexpr std::uint64_t kMaxSeedOffset = (std::uint64_t{1} << 32) - 1;
inline constexpr std::uint64_t kMaxSeedIndex = (std::uint64_t{1} << 24) - 1;

/// The training budget and bookkeeping (`train` section).
struct TrainConfig {
  int max_attempts{3600};
  std::int64_t max_steps{2'000'000};
  double max_wall_s{0.0};
  /// Converged = the first attempt after which this many attempts in a row complete.
  int converge_window{20};
  bool stop_when_solved{false};
  /// 0 = never: the last policy is the best.
  int eval_every_attempts{50};
  int eval_cycles{10};
  /// What the best policy is chosen on. `validation`: eval_cycles cycles chained on the nominal
  /// task, on one validation seed. `suite`: the validation suite, every condition of the test
  /// suite (eval.suite) on validation seeds of its own, validation_chains independent chains of
  /// validation_chain_cycles cycles each, ramps drawn per cycle; a policy scores its worst
  /// condition's completion (then that condition's rms), and the first condition screens: a policy
  /// whose completion there is below the best score cannot beat it and runs no further.
  std::string select_on{"validation"};
  int validation_chains{4};
  int validation_chain_cycles{5};
  /// Finalists against the winner's curse: the screening above keeps its best `finalists`
  /// policies (finalist_<n>.ckpt), and after training each is graded again on the validation
  /// suite's conditions in finalist_chains independent chains of validation_chain_cycles cycles,
  /// on seeds of their own (SeedStream::kFinalist); the best of that grade becomes policy.ckpt
  /// (finalists.csv lists them). 0: the screening's best is the policy.
  int finalists{0};
  int finalist_chains{20};
  /// One more condition of the finalists' grade, run first: the experiment's own task in one chain
  /// of this many cycles (re-posed only after a failure, as the final evaluation runs eval.cycles)
  /// with ramps drawn per cycle, so that a finalist which loses cycles far down a chain, where the
  /// suite's short chains do not go, scores that loss. 0: the suite's conditions only.
  int finalist_chain_cycles{0};
  int checkpoint_every_attempts{100};
  /// A larger file, but --resume continues exactly.
  bool checkpoint_replay{true};
  /// Accurate = a greedy evaluation that completes every cycle within this rms (summary.json's
  /// first_accurate_attempt, beside the streak of cycles_to_converge).
  double accurate_rms_mm{1.5};
  /// A spread of gaits to train on: each attempt draws its stride and step height as these
  /// multiples of gait.stride_m and gait.step_height_m, and (a cycloid gait) is a half ellipse with
  /// this probability. Evaluations keep the nominal gait. [1, 1] and 0 change nothing.
  std::array<double, 2> gait_stride_scale{1.0, 1.0};
  std::array<double, 2> gait_step_height_scale{1.0, 1.0};
  double gait_ellipse_probability{0.0};
  /// Training runs where evaluation goes: after a completed cycle the next attempt continues from
  /// where the limb stands (as evaluations chain cycles), up to this many cycles in a row; the
  /// chain's plant and gait are those drawn for its first attempt. A chain ends at a checkpoint
  /// interval's end (the env is rebuilt there), so a run resumes exactly from those. 1: every
  /// attempt starts from a home posture.
  int chain_cycles{1};
  /// A curriculum over the `randomize` ranges: attempts draw from the ranges narrowed around the
  /// nominal plant to this share of their extent (RandomizeConfig::Narrowed) at first, widened by
  /// randomize_width_step after each block of randomize_widen_window attempts that completed at
  /// least randomize_widen_completion of its cycles, up to the full ranges. 1: the full ranges
  /// from the start.
  double randomize_width_start{1.0};
  double randomize_width_step{0.25};
  double randomize_widen_completion{0.9};
  int randomize_widen_window{20};
  /// Hard plants (after EPOpt, Rajeswaran et al. 2017, which trains on the plants the policy does
  /// worst on): with this probability a chain's plant is one of the last hard_plant_memory plants
  /// an attempt failed on, instead of a fresh draw. 0: every plant is drawn.
  double hard_plant_probability{0.0};
  int hard_plant_memory{32};
  /// When the torque-balance term starts: `always`, or once tracking holds (`accurate`: at the
  /// first greedy evaluation that completes every cycle within accurate_rms_mm), its weight then
  /// rising linearly to reward.torque_balance over torque_ramp_attempts attempts.
  std::string torque_start{"always"};
  int torque_ramp_attempts{0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("max_attempts", max_attempts, "1", Range::Closed(0, 1e7),
            "attempts (gait cycles tried) at most");
    v.Field("max_steps", max_steps, "1", Range::Closed(1, 1e10), "environment steps at most");
    v.Field("max_wall_s", max_wall_s, "s", Range::Closed(0, 1e6), "wall-clock budget (0 = none)");
    v.Field("converge_window", converge_window, "1", Range::Closed(1, 1e5),
            "converged = this many completed attempts in a row");
    v.Flag("stop_when_solved", stop_when_solved,
           "stop once converged and a greedy evaluation completed every cycle");
    v.Field("eval_every_attempts", eval_every_attempts, "1", Range::Closed(0, 1e6),
            "greedy evaluation interval that keeps the best policy (0 = never)");
    v.Field("eval_cycles", eval_cycles, "1", Range::Closed(1, 1000),
            "cycles of each greedy evaluation during training");
    v.Choice("select_on", select_on, {"validation", "suite"},
             "the best policy is chosen on eval_cycles nominal cycles, or on the validation "
             "suite's worst condition");
    v.Field("validation_chains", validation_chains, "1", Range::Closed(1, 10000),
            "select_on suite: independent chains per condition");
    v.Field("validation_chain_cycles", validation_chain_cycles, "1", Range::Closed(1, 10000),
            "select_on suite and finalists: cycles per chain");
    v.Field("finalists", finalists, "1", Range::Closed(0, 100),
            "the screening keeps this many best policies, graded again after training on "
            "finalist_chains chains per validation-suite condition (0: the screening's best)");
    v.Field("finalist_chains", finalist_chains, "1", Range::Closed(1, 10000),
            "finalists: independent chains of validation_chain_cycles per condition");
    v.Field("finalist_chain_cycles", finalist_chain_cycles, "1", Range::Closed(0, 1e6),
            "finalists: one more condition, graded first: the experiment's own task chained over "
            "this many cycles, ramps drawn per cycle (0: none)");
    v.Field("checkpoint_every_attempts", checkpoint_every_attempts, "1", Range::Closed(1, 1e6),
            "last.ckpt interval, attempts");
    v.Flag("checkpoint_replay", checkpoint_replay,
           "keep the replay memory in last.ckpt (exact --resume)");
    v.Field("accurate_rms_mm", accurate_rms_mm, "mm", Range::LeftOpen(0, 1000),
            "first_accurate_attempt: the first evaluation completing every cycle within this rms");
    v.Field("gait_stride_scale", gait_stride_scale, "1", Range::LeftOpen(0, 10),
            "each attempt's stride per gait.stride_m, drawn in [lo, hi]");
    v.Field("gait_step_height_scale", gait_step_height_scale, "1", Range::LeftOpen(0, 10),
            "each attempt's step height per gait.step_height_m, drawn in [lo, hi]");
    v.Field("gait_ellipse_probability", gait_ellipse_probability, "1", Range::Closed(0, 1),
            "probability that an attempt of a cycloid gait tracks a half ellipse instead");
    v.Field("chain_cycles", chain_cycles, "1", Range::Closed(1, 1e6),
            "after a completed cycle the next attempt goes on from there, up to this many cycles "
            "in a row (1: every attempt starts from a home posture)");
    v.Field("randomize_width_start", randomize_width_start, "1", Range::Closed(0, 1),
            "curriculum: share of the randomize ranges drawn at first (1: the full ranges)");
    v.Field("randomize_width_step", randomize_width_step, "1", Range::LeftOpen(0, 1),
            "curriculum: the share added after each block of attempts that succeeded");
    v.Field("randomize_widen_completion", randomize_widen_completion, "1", Range::Closed(0, 1),
            "curriculum: a block widens the ranges when it completed at least this share");
    v.Field("randomize_widen_window", randomize_widen_window, "1", Range::Closed(1, 1e6),
            "curriculum: attempts per block");
    v.Field("hard_plant_probability", hard_plant_probability, "1", Range::Closed(0, 1),
            "probability that a chain replays a plant an attempt recently failed on");
    v.Field("hard_plant_memory", hard_plant_memory, "1", Range::Closed(1, 1e5),
            "failed plants remembered for replay");
    v.Choice("torque_start", torque_start, {"always", "accurate"},
             "the torque-balance term from the first attempt, or from the first accurate "
             "evaluation on");
    v.Field("torque_ramp_attempts", torque_ramp_attempts, "1", Range::Closed(0, 1e7),
            "attempts over which the torque-balance weight rises to reward.torque_balance once "
            "started");
  }
  /// The spread's ranges are ordered. @throws base::RuleBroken.
  void Validate() const;
};

/// What a test-suite condition must reach to pass (`eval.suite_pass`): suite.md's pass/FAIL
/// column, one verdict per condition and policy.
struct SuitePassConfig {
  /// 9 of the default 10 cycles: one failed cycle under a perturbation is tolerated, two are not.
  double min_completion_rate{0.9};
  /// The nominal accuracy bar (train.accurate_rms_mm, 1.5 mm) with a margin for the perturbed
  /// conditions (the quick start's policies track the nominal gait at about 0.5 mm rms).
  double max_tracking_rms_mm{2.0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("min_completion_rate", min_completion_rate, "1", Range::Closed(0, 1),
            "a suite condition passes with at least this share of its cycles completed");
    v.Field("max_tracking_rms_mm", max_tracking_rms_mm, "mm", Range::LeftOpen(0, 1000),
            "and a tracking error of at most this rms");
  }
};

/// The greedy evaluations (`eval` section): the validation episodes that choose the best policy
/// during training, the final evaluation, and the test suite (`eval.suite`, named sets of key
/// overrides; docs/design.md §5). Each has a seed stream of its own, so no episode both picks and
/// grades a policy.
struct EvalConfig {
  /// Chained without a reset while they complete.
  int cycles{10};
  /// Another value draws other validation and test episodes (the evaluation streams of RunSeed).
  std::uint64_t seed_offset{1000};
  /// Validation and test episodes start from postures drawn around the home posture (as
  /// task.home_spread_deg), so that on a gait without randomness they still differ from each other.
  double home_spread_deg{2.0};
  /// Cycles of each test-suite condition.
  int suite_cycles{10};
  /// The suite's cycles run as independent chains of at most this many: after them the limb is
  /// re-posed and a new chain starts from a home posture drawn as at any Reset. 0: one chain
  /// while the cycles complete.
  int suite_chain_cycles{0};
  /// Run the test suite after training too (`gaitlab eval RUN --suite` runs it on demand).
  bool run_suite{false};
  SuitePassConfig suite_pass;

  template <class V>
  void Describe(V& v) {
    v.Field("cycles", cycles, "1", base::Range::Closed(1, 100000),
            "final evaluation cycles, chained while they complete");
    v.Field("seed_offset", seed_offset, "", base::Range::Closed(0, kMaxSeedOffset),
            "selects the validation and test episodes (the evaluation seed streams' offset)");
    v.Field("home_spread_deg", home_spread_deg, "deg", base::Range::Closed(0, 90),
            "validation and test episodes start from home postures drawn within this spread");
    v.Field("suite_cycles", suite_cycles, "1", base::Range::Closed(1, 100000),
            "cycles of each test-suite condition");
    v.Field("suite_chain_cycles", suite_chain_cycles, "1", base::Range::Closed(0, 100000),
            "the suite restarts from a home posture after this many cycles in a row "
            "(independent chains; 0 = no limit)");
    v.Flag("run_suite", run_suite, "run the test suite (eval.suite) after training too");
    v.Section("suite_pass", suite_pass);
  }
};

/// What a run writes besides its numbers (`output` section).
struct OutputConfig {
  /// The video too, unless render.video is false.
  bool figures{true};
  /// The metrics use every cycle.
  int eval_log_cycles{3};

  template <class V>
  void Describe(V& v) {
    v.Flag("figures", figures, "draw the run's figures");
    v.Field("eval_log_cycles", eval_log_cycles, "1", base::Range::Closed(1, 100000),
            "evaluation cycles written to eval.csv");
  }
};

struct ExperimentConfig {
  std::uint64_t seed{1};
  std::string controller{"dqn"};
  /// The policy trained on one gait applied to another.
  std::string policy_from;
  TrainConfig train;
  EvalConfig eval;
  OutputConfig output;
  render::RunFigureOptions render;
  sim2d::LimbConfig limb;
  sim2d::LoadConfig load;
  sim2d::TerrainConfig terrain;
  /// The physics engine (`sim.engine`), and how any engine steps the world (the rest of `sim`).
  sim2d::engines::EngineConfig engine;
  sim2d::SimConfig sim;
  sim2d::MotorConfig motor;
  sim2d::SensorConfig sensor;
  /// Training's domain randomisation.
  sim2d::RandomizeConfig randomize;
  sim2d::TaskConfig task;
  sim2d::IkConfig ik;
  agent::DqnConfig dqn;
  /// The real limb on the CAN bus; its model (limb, load, gravity, period) is LimbModelOf's.
  hw::CanLimbConfig real;
  /// The motor emulator of `gaitlab emulate` and of dry runs.
  hw::EmulatorConfig emulator;

  template <class V>
  void Describe(V& v) {
    v.Field("seed", seed, "", base::Range{}, "seed of every generator of the run");
    v.Choice("controller", controller, {"dqn", "ik"},
             "dqn: learn a policy; ik: the damped-least-squares IK baseline (no training)");
    v.Text("policy_from", policy_from,
           "run folder whose policy.ckpt is evaluated instead of training ({seed} = the seed)");
    v.Section("train", train);
    v.Section("eval", eval);
    v.Section("output", output);
    v.Section("render", render);
    v.Section("limb", limb);
    v.Section("load", load);
    v.Section("terrain", terrain);
    v.Section("sim", engine);
    v.Section("sim", sim);
    v.Section("motor", motor);
    v.Section("sensor", sensor);
    v.Section("randomize", randomize);
    v.Inline(task);  // gait, ramp, reward, actions, state and task.*
    v.Section("ik", ik);
    v.Section("dqn", dqn);
    v.Section("real", real);
    v.Section("emulator", emulator);
    // Keys that moved to the motor section (one motor model for sim, emulator and real limb).
    v.Renamed("sim.actuator.kp_nm_per_rad", "motor.kp_nm_per_rad");
    v.Renamed("sim.actuator.kd_nm_s_per_rad", "motor.kd_nm_s_per_rad");
    v.Renamed("sim.actuator.bias_feedforward", "motor.bias_feedforward");
    v.Renamed("sim.actuator.windup_limit_factor", "motor.windup_limit_factor");
    v.Renamed("limb.torque_limit_nm", "motor.torque_limit_nm");
    for (const char* key : {"direction", "gear_ratio", "zero_offset_rad", "kp_nm_per_rad",
                            "kd_nm_s_per_rad", "bias_feedforward", "windup_limit_factor"}) {
      v.Renamed(std::string("real.") + key, std::string("motor.") + key);
    }
    for (const char* key : {"name", "p_min_rad", "p_max_rad", "v_min_rad_s", "v_max_rad_s",
                            "kp_min", "kp_max", "kd_min", "kd_max", "t_min_nm", "t_max_nm"}) {
      v.Renamed(std::string("real.motor.") + key, std::string("motor.") + key);
    }
    // The pixel sizes of the figures before they were sized as printed (mm and pt, docs/design.md
    // §6). A run folder's config.yaml from then still loads for `gaitlab eval` and `compare`:
    // these keys are ignored with a warning naming what sizes the figures now.
    for (const auto& [key, instead] : std::initializer_list<std::pair<const char*, const char*>>{
             {"scale", "render.width_mm and render.dpi size a figure"},
             {"supersample", "the figures are drawn anti-aliased"},
             {"line_width_px", "use render.line_width_pt"},
             {"thin_line_px", "use render.thin_line_pt"},
             {"marker_radius_px", "use render.marker_radius_pt"},
             {"font_scale", "use render.font_size_pt"},
             {"label_font_factor", "use render.label_font_size_pt"},
             {"title_font_factor", "use render.title_font_size_pt"},
             {"padding_px", "use render.padding_pt"},
             {"tick_length_px", "use render.tick_length_pt"},
             {"panel_width_px", "use render.width_mm"},
             {"panel_height_px", "use render.panel_height_mm"}}) {
      v.Retired(std::string("render.") + key, instead);
    }
  }
  /// Rules across sections: the sim's capsules and the task fit the limb, the commands fit the
  /// motors. @throws RuleBroken.
  void Validate() const;
};

/// What CanLimb knows of the limb: this experiment's limb, load, gravity and control period.
hw::LimbModel LimbModelOf(const ExperimentConfig& config);

/// The one schema of every key (the loader, --list-keys and docs/experiment-files.md all read it).
const schema::Schema<ExperimentConfig>& ExperimentSchema();

/// Loads and validates an experiment file with `--set` overrides. @throws schema::ConfigError.
schema::Experiment<ExperimentConfig> LoadExperiment(const std::string& path,
                                                    const std::vector<std::string>& overrides);

/// Loads `experiment` with `sets` (KEY=VALUE), or the defaults with `sets` applied when
/// `experiment` is empty. @throws schema::ConfigError.
ExperimentConfig LoadConfigOrDefaults(const std::string& experiment,
                                      const std::vector<std::string>& sets);

/// The resolved experiment as YAML (config.yaml of a run): every key, and the test suite.
std::string EmitExperiment(const schema::Experiment<ExperimentConfig>& experiment);

/// One member of `experiment`'s sweep as it runs: the variant's assignments applied, named
/// EXPERIMENT/VARIANT, no sweep of its own. Its config.yaml loads back as the same experiment.
/// @throws ConfigError for an assignment against a rule (the loader has checked each variant).
schema::Experiment<ExperimentConfig> SweepMember(
    const schema::Experiment<ExperimentConfig>& experiment, const schema::SweepVariant& variant);

/// Derives a component's seed from the experiment seed (SplitMix64 of seed and stream). For one
/// seed it is one-to-one in the stream: distinct streams give distinct seeds.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream);

/// The seed streams of a run (docs/design.md §10), one table. Every generator a run seeds is
/// seeded by RunSeed(config, stream, index).
enum class SeedStream : std::uint64_t {
  kLearner = 1,      ///< the DQN's weights, exploration and replay sampling
  kTrainingEnv,      ///< the training env (ramps, start postures, its sensors); index: interval
  kRandomize,        ///< a training chain's plant; index: attempt
  kGait,             ///< a training attempt's gait within train.gait_*; index: attempt
  kHardPlant,        ///< whether and which hard plant a chain replays; index: attempt
  kEmulator,         ///< the motor emulator's faults
  kValidation,       ///< the validation episodes of train.select_on validation
  kValidationSuite,  ///< the validation suite; index: condition
  kEvaluation,       ///< the final evaluation
  kSuite,            ///< the test suite; index: condition
  kFinalist,         ///< the finalists' second grade (train.finalists); index: condition
};
/// The evaluation streams (kValidation on) carry eval.seed_offset, which moves them all at once.
/// The largest index of a stream is kMaxSeedIndex, the largest offset kMaxSeedOffset.

/// The seed of generator `index` of `stream`: DeriveSeed(config.seed, code), the code packing the
/// stream (bits 56–63), eval.seed_offset for the evaluation streams (bits 24–55) and the index
/// (bits 0–23). Distinct (stream, offset, index) give distinct codes, so no two generators of a run
/// share a seed: training never meets a validation or test episode, whatever the offset or the
/// number of attempts. The index must be at most kMaxSeedIndex (checked).
std::uint64_t RunSeed(const ExperimentConfig& config, SeedStream stream, std::uint64_t index = 0);

}  // namespace app::lab
