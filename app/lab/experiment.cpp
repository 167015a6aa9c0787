#include "app/lab/experiment.h"

#include <algorithm>
#include <iostream>

#include "agent/replay_memory.h"
#include "base/demand.h"
#include "base/format.h"

namespace app::lab {

void TrainConfig::Validate() const {
  for (const auto* range : {&gait_stride_scale, &gait_step_height_scale}) {
    base::Require((*range)[0] <= (*range)[1], (*range)[0], "at most {}", (*range)[1]);
  }
}

void ExperimentConfig::Validate() const {
  sim2d::CheckSimFitsLimb(sim, limb);
  sim2d::CheckTaskFitsLimb(task, limb);
  // The gait spread's largest stride and step must fit the limb as the nominal gait does.
  sim2d::TaskConfig widest = task;
  widest.gait.stride_m *= train.gait_stride_scale[1];
  widest.gait.step_height_m *= train.gait_step_height_scale[1];
  try {
    sim2d::CheckTaskFitsLimb(widest, limb);
  } catch (const base::RuleBroken& e) {
    base::Require(false, train.gait_stride_scale,
                  "a spread whose widest gait (stride " + base::FormatNumber(widest.gait.stride_m) +
                      " m, step " + base::FormatNumber(widest.gait.step_height_m) +
                      " m) fits the limb, which needs " +
                      e.Expected(base::KeyMap().Add("", widest).Add("limb", limb)));
  }
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    const double v_max =
        std::min(-motor.ranges.v_min_rad_s, motor.ranges.v_max_rad_s) / motor.gear_ratio[i];
    base::Require(limb.velocity_limit_rad_s <= v_max, limb.velocity_limit_rad_s,
                  "within the motors' speed range ({} and {} over {})", motor.ranges.v_min_rad_s,
                  motor.ranges.v_max_rad_s, motor.gear_ratio[i]);
  }
  hw::CheckRealFitsMotor(real, motor);
  const std::uint64_t per_transition = agent::ReplayMemory::BytesPerTransition(task.state.size());
  const std::uint64_t most = agent::kMaxReplayBytes / per_transition;
  base::Require(static_cast<std::uint64_t>(dqn.replay_capacity) <= most, dqn.replay_capacity,
                "at most " + std::to_string(most) + " transitions of this state (" +
                    std::to_string(agent::kMaxReplayBytes >> 30) + " GiB of replay memory)");
}

hw::LimbModel LimbModelOf(const ExperimentConfig& config) {
  return {config.limb, config.load.Modelled(), config.motor, config.terrain.gravity_m_s2,
          config.sim.control_period_s};
}

const schema::Schema<ExperimentConfig>& ExperimentSchema() {
  static const schema::Schema<ExperimentConfig> schema;
  return schema;
}

namespace {

// Keys a suite condition may not set: the suite evaluates the run's trained policies, so what
// trains, seeds, names the controller or is written after the evaluation would do nothing, or
// (controller) report another controller under the policies' labels.
bool DoesNothingInACondition(const std::string& key) {
  for (const char* section : {"train.", "dqn.", "eval.", "output.", "render."}) {
    if (key.rfind(section, 0) == 0) return true;
  }
  return key == "seed" || key == "policy_from" || key == "controller";
}

// The suite's conditions set keys that act on an evaluation, and keep the state and the actions
// the policies were trained with. Checked at load, so a run does not fail after its training.
void CheckSuite(const schema::Experiment<ExperimentConfig>& experiment, const std::string& source) {
  std::vector<schema::ConfigIssue> issues;
  const ExperimentConfig& base = experiment.config;
  for (const schema::SweepVariant& condition : experiment.suite) {
    const std::string where = "suite condition '" + condition.name + "': ";
    bool settable = true;
    for (const schema::Assignment& a : condition.assignments) {
      if (DoesNothingInACondition(a.key)) {
        settable = false;
        issues.push_back({source, 0, "eval.suite." + condition.name + "." + a.key,
                          where + a.key +
                              " does nothing in a condition (the suite evaluates the run's "
                              "trained policies: set train.*, dqn.*, eval.*, output.*, "
                              "render.*, seed, controller and policy_from outside eval.suite)"});
      }
    }
    if (!settable) continue;
    ExperimentConfig config = base;
    ExperimentSchema().ApplyAssignments(config, condition.assignments,
                                        "eval.suite." + condition.name);
    if (config.task.state.size() != base.task.state.size() ||
        config.task.actions.levels_rad_s.size() != base.task.actions.levels_rad_s.size()) {
      issues.push_back(
          {source, 0, "eval.suite." + condition.name,
           where + "its state has " + std::to_string(config.task.state.size()) + " values and " +
               std::to_string(config.task.actions.levels_rad_s.size()) +
               " action levels, the policies' " + std::to_string(base.task.state.size()) + " and " +
               std::to_string(base.task.actions.levels_rad_s.size()) +
               ": a condition keeps state.* and actions.levels_rad_s' size"});
    }
  }
  if (!issues.empty()) throw schema::ConfigError(std::move(issues));
}

// The figures' sizes leave every panel room for its text: checked at load on a stand-in run, so a
// run does not fail at its figures after its training (or a real limb's run).
void CheckFigureSizes(const ExperimentConfig& config, const std::string& source,
                      const std::string& where) {
  if (!config.output.figures) return;
  try {
    render::CheckRunFigureLayout(config.render);
  } catch (const render::PanelTooSmall& e) {
    const render::PlotStyle& s = config.render.style;
    throw schema::ConfigError(
        {{source, 0, "render",
          where + "render.width_mm = " + base::FormatNumber(s.width_mm) +
              ", render.panel_height_mm = " + base::FormatNumber(s.panel_height_mm) +
              ", render.font_size_pt = " + base::FormatNumber(s.font_size_pt) +
              ", render.label_font_size_pt = " + base::FormatNumber(s.label_font_size_pt) +
              ", render.title_font_size_pt = " + base::FormatNumber(s.title_font_size_pt) +
              ", render.padding_pt = " + base::FormatNumber(s.padding_pt) +
              " do not fit together: " + e.what() + " (or set output.figures: false)"}});
  }
}

}  // namespace

schema::Experiment<ExperimentConfig> LoadExperiment(const std::string& path,
                                                    const std::vector<std::string>& overrides) {
  schema::Experiment<ExperimentConfig> experiment = ExperimentSchema().Load(path, overrides);
  // On stderr: the command's log may not be set up yet, and stdout carries its results.
  for (const std::string& warning : experiment.warnings)
    std::cerr << "warning: " << warning << "\n";
  CheckSuite(experiment, path);
  CheckFigureSizes(experiment.config, path, "");
  for (const schema::SweepVariant& variant : experiment.sweep) {
    const bool sets_figures = std::any_of(
        variant.assignments.begin(), variant.assignments.end(), [](const schema::Assignment& a) {
          return a.key.rfind("render.", 0) == 0 || a.key.rfind("output.", 0) == 0;
        });
    if (sets_figures) {
      CheckFigureSizes(SweepMember(experiment, variant).config, path,
                       "sweep member '" + variant.name + "': ");
    }
  }
  return experiment;
}

ExperimentConfig LoadConfigOrDefaults(const std::string& experiment,
                                      const std::vector<std::string>& sets) {
  if (!experiment.empty()) return LoadExperiment(experiment, sets).config;
  return ExperimentSchema().LoadDefaults(sets).config;
}

std::string EmitExperiment(const schema::Experiment<ExperimentConfig>& experiment) {
  return ExperimentSchema().Emit(experiment.config, experiment.name, experiment.description,
                                 experiment.suite);
}

schema::Experiment<ExperimentConfig> SweepMember(
    const schema::Experiment<ExperimentConfig>& experiment, const schema::SweepVariant& variant) {
  schema::Experiment<ExperimentConfig> member = experiment;
  ExperimentSchema().ApplyAssignments(member.config, variant.assignments, experiment.files.front());
  member.name = experiment.name + "/" + variant.name;
  member.sweep.clear();
  return member;
}

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64 of the pair: streams of one seed are decorrelated, and nearby seeds are too.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t RunSeed(const ExperimentConfig& config, SeedStream stream, std::uint64_t index) {
  constexpr int kStreamShift = 56;
  constexpr int kOffsetShift = 24;
  // Attempts, intervals and conditions stay far below the index's bound, the offset within its
  // key's range.
  GAITLAB_DEMAND(index <= kMaxSeedIndex && config.eval.seed_offset <= kMaxSeedOffset);
  const auto code = static_cast<std::uint64_t>(stream) << kStreamShift;
  const std::uint64_t offset = stream >= SeedStream::kValidation ? config.eval.seed_offset : 0;
  return DeriveSeed(config.seed, code | offset << kOffsetShift | index);
}

}  // namespace app::lab
