#include "app/lab/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "agent/dqn.h"
#include "app/lab/controllers.h"
#include "app/lab/evaluate.h"
#include "app/lab/progress.h"
#include "app/lab/run_folder.h"
#include "app/lab/sim_task.h"
#include "app/live/live_server.h"
#include "hw/stop_signal.h"
#include "render/csv.h"

namespace sim2d {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PlantVariation, payload_scale, model_payload_scale,
                                   link_mass_scale, friction_scale, torque_scale, extra_latency_s,
                                   extra_angle_noise_rad, extra_velocity_noise_rad_s, noise_seed)
}  // namespace sim2d

namespace app::lab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <std::size_t N>
constexpr std::array<double, N> NaNs() {
  std::array<double, N> a;
  a.fill(kNaN);
  return a;
}

/// One row of train.csv (docs/run-folder.md).
struct AttemptRow {
  int attempt = 0;
  int steps = 0;
  long long total_steps = 0;
  int points_reached = 0;
  int points_per_cycle = 0;
  bool completed = false;
  std::string fail_cause = "none";
  double ret = 0.0;
  double epsilon = 0.0;
  double loss = kNaN;
  double wall_s = 0.0;
  double eval_completion = kNaN;
  /// The greedy evaluation's tracking rms, mm (NaN when none ran, and in the rows of a last.ckpt
  /// written before train.csv had it).
  double eval_rms_mm = kNaN;
  /// Each reward term summed over the attempt's steps, in sim2d::RewardTerms::kNames' order; NaN in
  /// the rows of a last.ckpt written before train.csv had them.
  std::array<double, sim2d::RewardTerms::kNumTerms> reward = NaNs<sim2d::RewardTerms::kNumTerms>();
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(AttemptRow, attempt, steps, total_steps,
                                                points_reached, points_per_cycle, completed,
                                                fail_cause, ret, epsilon, loss, wall_s,
                                                eval_completion, eval_rms_mm, reward)

/// A policy the screening kept for the second grade (train.finalists): the evaluation's attempt,
/// its file's slot (FinalistFile) and its screening verdict.
struct Finalist {
  int attempt = 0;
  int slot = 0;
  double completion = 0.0;
  double rms_mm = 0.0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(Finalist, attempt, slot, completion, rms_mm)

/// Everything the loop carries across attempts; stored in last.ckpt for --resume.
struct LoopState {
  int attempt = 0;
  long long total_steps = 0;
  double wall_s = 0.0;
  int streak = 0;
  int converged_at = -1;
  int first_accurate = -1;  ///< the first evaluation's attempt that met train.accurate_rms_mm
  bool have_best = false;
  double best_completion = -1.0;
  double best_rms_mm = 0.0;
  double best_torque_diff_nm = kNaN;  ///< the best policy's (its first condition's), N·m
  double last_eval_completion = kNaN;
  std::array<long long, sim2d::kNumFailCauses> fail_causes{};
  std::vector<AttemptRow> rows;
  /// The training env's generator, so a run stopped between checkpoint intervals resumes exactly.
  std::string env_generator;
  /// The randomization curriculum: the share of the ranges drawn, and the current block's counts.
  double randomize_width = 1.0;
  int block_attempts = 0;
  int block_completed = 0;
  /// Plants attempts failed on (train.hard_plant_*), a ring whose next slot is hard_plants_next.
  std::vector<sim2d::PlantVariation> hard_plants;
  int hard_plants_next = 0;
  std::vector<Finalist> finalists;  ///< at most train.finalists, in no order
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LoopState, attempt, total_steps, wall_s, streak,
                                                converged_at, first_accurate, have_best,
                                                best_completion, best_rms_mm, best_torque_diff_nm,
                                                last_eval_completion, fail_causes, rows,
                                                env_generator, randomize_width, block_attempts,
                                                block_completed, hard_plants, hard_plants_next,
                                                finalists)

// The torque-balance term's share of its weight at attempt `attempt` (train.torque_start).
double TorqueBalanceScale(const TrainConfig& tc, int attempt, int first_accurate) {
  if (tc.torque_start == "always") return 1.0;
  if (first_accurate < 0) return 0.0;
  if (tc.torque_ramp_attempts == 0) return 1.0;
  return std::min(1.0, static_cast<double>(attempt - first_accurate) / tc.torque_ramp_attempts);
}

// JSON has no NaN: the checkpoint's blob stores NaN as null.
nlohmann::json NanToNull(nlohmann::json j) {
  if (j.is_number_float() && std::isnan(j.get<double>())) return nullptr;
  if (j.is_structured()) {
    for (auto& v : j) v = NanToNull(v);
  }
  return j;
}
nlohmann::json NullToNan(nlohmann::json j) {
  if (j.is_null()) return kNaN;
  if (j.is_structured()) {
    for (auto& v : j) v = NullToNan(v);
  }
  return j;
}

void WriteTrainCsv(const std::vector<AttemptRow>& rows, const std::filesystem::path& path) {
  std::vector<std::string> header{"attempt",          "steps",     "total_steps", "points_reached",
                                  "points_per_cycle", "completed", "fail_cause",  "return",
                                  "epsilon",          "loss",      "wall_s",      "eval_completion",
                                  "eval_rms_mm"};
  const std::vector<std::string> rewards = RewardColumns();
  header.insert(header.end(), rewards.begin(), rewards.end());
  render::CsvWriter t(header);
  for (const AttemptRow& r : rows) {
    t.Row().Add(r.attempt).Add(r.steps).Add(r.total_steps).Add(r.points_reached);
    t.Add(r.points_per_cycle).Add(r.completed ? 1 : 0).Add(r.fail_cause).Add(r.ret);
    t.Add(r.epsilon).Add(r.loss).Add(r.wall_s).Add(r.eval_completion).Add(r.eval_rms_mm);
    for (const double sum : r.reward) t.Add(sum);
  }
  t.Write(path.string());
}

/// What the best policy is chosen by: the completion and rms of the condition it did worst in
/// (the nominal validation's, with train.select_on validation), the first suite condition's
/// metrics, how many conditions ran (fewer than asked: the verdict is only known to lose), and the
/// long chain's metrics when one ran (train.finalist_chain_cycles).
struct Verdict {
  double completion = 0.0;
  double rms_mm = 0.0;
  EvalMetrics first;
  int conditions = 0;
  std::optional<EvalMetrics> chain;
};

// Ranks by completion, then the lower rms.
bool Better(double completion, double rms_mm, double than_completion, double than_rms_mm) {
  return completion > than_completion || (completion == than_completion && rms_mm < than_rms_mm);
}

// The validation suite (train.select_on suite, and the finalists' second grade): each condition of
// `suite` on the episodes of seed(config, condition), in `chains` independent chains of
// train.validation_chain_cycles with ramps drawn per cycle; the verdict is the worst condition's.
// With `chain_cycles` > 0 one more condition runs first: the experiment's own task in one chain of
// that many cycles (re-posed only after a failure), ramps drawn per cycle, on the episodes of
// seed(config, suite.size()), an index no suite condition has. With a verdict to beat (`bar`), a
// policy stops running conditions once its worst so far cannot beat it (the first condition is the
// cheap screen), and its verdict is then only known to lose.
Verdict ValidateOnSuite(const ExperimentConfig& config,
                        const std::vector<ResolvedSuiteCondition>& suite,
                        const ControllerStep& greedy, int chains,
                        std::uint64_t (*seed)(const ExperimentConfig&, int),
                        const std::optional<Verdict>& bar, int chain_cycles = 0) {
  const int suite_chain_cycles = config.train.validation_chain_cycles;
  Verdict v;
  // Scores one condition's metrics; false once the verdict cannot beat `bar`.
  auto score = [&](const EvalMetrics& m) {
    if (v.conditions == 0 || Better(v.completion, v.rms_mm, m.completion_rate, m.tracking_rms_mm)) {
      v.completion = m.completion_rate;
      v.rms_mm = m.tracking_rms_mm;
    }
    ++v.conditions;
    return !bar || Better(v.completion, v.rms_mm, bar->completion, bar->rms_mm);
  };
  if (chain_cycles > 0) {
    ExperimentConfig c = config;
    c.task.ramp.per_cycle = true;
    v.chain =
        EvaluateFresh(c, greedy, chain_cycles, 0, seed(config, static_cast<int>(suite.size())));
    if (!score(*v.chain)) return v;
  }
  for (std::size_t i = 0; i < suite.size(); ++i) {
    ExperimentConfig c = suite[i].config;
    c.task.ramp.per_cycle = true;
    const EvalMetrics m = EvaluateFresh(c, greedy, chains * suite_chain_cycles, suite_chain_cycles,
                                        seed(config, static_cast<int>(i)));
    if (i == 0) v.first = m;
    if (!score(m)) break;
  }
  return v;
}

// A finalist's checkpoint in the run folder.
std::string FinalistFile(int slot) {
  return "finalist_" + std::to_string(slot) + ".ckpt";
}

// The finalists' second grade (train.finalists): each graded on the validation suite in
// train.finalist_chains chains per condition, after train.finalist_chain_cycles chained cycles of
// the experiment's own task when asked, on FinalistSeed's episodes, best screened first (so that
// the early stop against the best graded so far cuts the most). The best of that grade is copied
// to policy.ckpt; finalists.csv lists both grades and the long chain's.
void RegradeFinalists(const ExperimentConfig& config,
                      const std::vector<ResolvedSuiteCondition>& suite,
                      std::vector<Finalist> finalists, const std::filesystem::path& run_dir) {
  std::sort(finalists.begin(), finalists.end(), [](const Finalist& a, const Finalist& b) {
    return Better(a.completion, a.rms_mm, b.completion, b.rms_mm) ||
           (!Better(b.completion, b.rms_mm, a.completion, a.rms_mm) && a.attempt < b.attempt);
  });
  std::vector<Verdict> grades;
  std::size_t chosen = 0;
  for (std::size_t i = 0; i < finalists.size(); ++i) {
    const LoadedController policy =
        LoadController(config, run_dir, FinalistFile(finalists[i].slot));
    const std::optional<Verdict> bar =
        grades.empty() ? std::nullopt : std::optional<Verdict>(grades[chosen]);
    grades.push_back(ValidateOnSuite(config, suite, policy.step, config.train.finalist_chains,
                                     FinalistSeed, bar, config.train.finalist_chain_cycles));
    if (bar && Better(grades[i].completion, grades[i].rms_mm, bar->completion, bar->rms_mm))
      chosen = i;
  }
  const std::filesystem::path policy = run_dir / "policy.ckpt";
  const std::filesystem::path staged = run_dir / "policy.ckpt.tmp";
  std::filesystem::copy_file(run_dir / FinalistFile(finalists[chosen].slot), staged,
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::rename(staged, policy);

  render::CsvWriter t({"rank", "attempt", "file", "screen_completion", "screen_rms_mm",
                       "grade_completion", "grade_rms_mm", "grade_conditions", "chain_completion",
                       "chain_rms_mm", "chosen"});
  for (std::size_t i = 0; i < finalists.size(); ++i) {
    const Finalist& f = finalists[i];
    const std::optional<EvalMetrics>& chain = grades[i].chain;
    t.Row().Add(static_cast<int>(i + 1)).Add(f.attempt).Add(FinalistFile(f.slot));
    t.Add(f.completion).Add(f.rms_mm).Add(grades[i].completion).Add(grades[i].rms_mm);
    t.Add(grades[i].conditions).Add(chain ? chain->completion_rate : kNaN);
    t.Add(chain ? chain->tracking_rms_mm : kNaN).Add(i == chosen ? 1 : 0);
  }
  t.Write((run_dir / "finalists.csv").string());
  const int chain_cycles = config.train.finalist_chain_cycles;
  spdlog::info(
      "finalists: {} graded again on {} cycles per condition{}; policy.ckpt is attempt {}'s "
      "(worst condition {:.3f}, {:.2f} mm), screened {} of {} (the screening's best: attempt {}, "
      "{:.3f} there)",
      finalists.size(), config.train.finalist_chains * config.train.validation_chain_cycles,
      chain_cycles > 0 ? fmt::format(" and {} chained", chain_cycles) : "",
      finalists[chosen].attempt, grades[chosen].completion, grades[chosen].rms_mm, chosen + 1,
      finalists.size(), finalists[0].attempt, grades[0].completion);
}

// The agent's float copy of a state, into a buffer the caller keeps (no allocation once sized).
void ToFloat(const Eigen::VectorXd& v, std::vector<float>& out) {
  out.resize(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out[i] = static_cast<float>(v[i]);
}

}  // namespace

TrainResult Train(const ExperimentConfig& config, const std::vector<ResolvedSuiteCondition>& suite,
                  const std::filesystem::path& run_dir, bool resume, live::LiveServer* live,
                  const EvaluationCallback& on_evaluation) {
  const TrainConfig& tc = config.train;
  const std::filesystem::path last_ckpt = run_dir / "last.ckpt";
  const std::filesystem::path best_ckpt = run_dir / "policy.ckpt";

  // The limb and env are rebuilt at every checkpoint boundary with a seed of their own, so a
  // resumed run continues with exactly the physics and ramp draws of an uninterrupted one.
  auto make_task = [&](int attempt) {
    return std::make_unique<SimTask>(
        config, RunSeed(config, SeedStream::kTrainingEnv,
                        static_cast<std::uint64_t>(attempt / tc.checkpoint_every_attempts)));
  };
  std::unique_ptr<SimTask> task = make_task(0);
  agent::Dqn dqn(task->env.state_size(), task->env.num_actions(), config.dqn,
                 RunSeed(config, SeedStream::kLearner));
  LoopState s;
  s.randomize_width = tc.randomize_width_start;
  if (resume) {
    dqn.Restore(last_ckpt.string());  // checks the file's network shape against this experiment's
    s = NullToNan(ParseRunJson(dqn.extra(), last_ckpt.string())).get<LoopState>();
    task = make_task(s.attempt);
    if (!s.env_generator.empty()) task->env.SetGeneratorState(s.env_generator);
    spdlog::info("resumed from {} at attempt {} ({} steps)", last_ckpt.string(), s.attempt,
                 s.total_steps);
  }
  const int points_per_cycle = static_cast<int>(task->env.plan().size()) - 1;

  auto save_last = [&] {
    // At an interval's end the next attempt builds a fresh env; within one, it goes on with this.
    s.env_generator =
        s.attempt % tc.checkpoint_every_attempts == 0 ? "" : task->env.generator_state();
    // last.ckpt first: a process killed in between leaves train.csv behind it, never ahead (a
    // resume writes train.csv again from last.ckpt's rows).
    dqn.Save(last_ckpt.string(), tc.checkpoint_replay, NanToNull(s).dump());
    WriteTrainCsv(s.rows, run_dir / "train.csv");
  };
  // The worst of the finalists kept (train.finalists), which a policy must beat to join them.
  auto worst_finalist = [&] {
    return std::min_element(s.finalists.begin(), s.finalists.end(),
                            [](const Finalist& a, const Finalist& b) {
                              return Better(b.completion, b.rms_mm, a.completion, a.rms_mm);
                            });
  };
  // The verdict a policy must beat to be kept: the best's, or with train.finalists the worst
  // finalist's once there are as many as kept (none before).
  auto screen_bar = [&]() -> std::optional<Verdict> {
    if (tc.finalists == 0) {
      if (!s.have_best) return std::nullopt;
      return Verdict{s.best_completion, s.best_rms_mm, {}, 0, std::nullopt};
    }
    if (static_cast<int>(s.finalists.size()) < tc.finalists) return std::nullopt;
    const Finalist& worst = *worst_finalist();
    return Verdict{worst.completion, worst.rms_mm, {}, 0, std::nullopt};
  };
  // Keeps the policy among the finalists when there is room, or in the slot of the worst one kept
  // when it beats that one (once: the last policy is evaluated again after the last attempt).
  auto keep_finalist = [&](const Verdict& v) {
    if (std::any_of(s.finalists.begin(), s.finalists.end(),
                    [&](const Finalist& k) { return k.attempt == s.attempt; }))
      return;
    Finalist f{s.attempt, static_cast<int>(s.finalists.size()), v.completion, v.rms_mm};
    if (static_cast<int>(s.finalists.size()) < tc.finalists) {
      s.finalists.push_back(f);
    } else {
      const auto worst = worst_finalist();
      if (!Better(v.completion, v.rms_mm, worst->completion, worst->rms_mm)) return;
      f.slot = worst->slot;
      *worst = f;
    }
    dqn.Save((run_dir / FinalistFile(f.slot)).string(), false);
  };
  // Greedy evaluation: keep the policy with the best completion, then the lowest tracking error
  // (of its worst validation condition with train.select_on suite).
  Verdict v;  // the last evaluation's
  auto evaluate_and_keep_best = [&] {
    const ControllerStep greedy = GreedyController(dqn);
    v = Verdict{};
    if (tc.select_on == "suite") {
      v = ValidateOnSuite(config, suite, greedy, tc.validation_chains, ValidationSuiteSeed,
                          screen_bar());
    } else {
      v.first = EvaluateFresh(config, greedy, tc.eval_cycles, 0, ValidationSeed(config));
      v.completion = v.first.completion_rate;
      v.rms_mm = v.first.tracking_rms_mm;
    }
    const EvalMetrics& m = v.first;
    s.last_eval_completion = m.completion_rate;
    if (live)
      live->PublishEval({s.attempt, m.completion_rate, m.tracking_rms_mm, m.tracking_max_mm});
    if (s.first_accurate < 0 && m.completion_rate == 1.0 &&
        m.tracking_rms_mm <= tc.accurate_rms_mm) {
      s.first_accurate = s.attempt;
    }
    if (!s.have_best || Better(v.completion, v.rms_mm, s.best_completion, s.best_rms_mm)) {
      s.have_best = true;
      s.best_completion = v.completion;
      s.best_rms_mm = v.rms_mm;
      s.best_torque_diff_nm = m.torque_diff_nm;
      dqn.Save(best_ckpt.string(), false);
    }
    if (tc.finalists > 0) keep_finalist(v);
    return m;
  };

  Progress progress("train", tc.max_attempts, "attempts");
  std::deque<bool>
      window;  // completions of the last converge_window attempts, for the progress line
  const auto start = std::chrono::steady_clock::now();
  const double wall_before = s.wall_s;
  auto wall_now = [&] {
    return wall_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };

  std::vector<float> state, next;  // the agent's copies of s and s', reused step after step
  const bool gait_spread = tc.gait_stride_scale != std::array<double, 2>{1.0, 1.0} ||
                           tc.gait_step_height_scale != std::array<double, 2>{1.0, 1.0} ||
                           tc.gait_ellipse_probability > 0.0;
  int chained = 0;              // cycles the limb has completed in a row since its last Reset
  sim2d::PlantVariation plant;  // the chain's
  bool stopped_by_callback = false;
  while (s.attempt < tc.max_attempts && s.total_steps < tc.max_steps &&
         (tc.max_wall_s <= 0 || wall_now() < tc.max_wall_s)) {
    if (s.attempt > 0 && s.attempt % tc.checkpoint_every_attempts == 0) {
      task = make_task(s.attempt);
      chained = 0;
    }
    sim2d::TrackingEnv& env = task->env;
    AttemptRow row;
    row.attempt = ++s.attempt;
    row.points_per_cycle = points_per_cycle;
    double loss_sum = 0.0;
    int loss_count = 0;
    sim2d::RewardTerms attempt_terms;  // each reward term summed over the attempt

    // Start: go on with the chain after a completed cycle, or end it and re-pose the limb on a
    // plant of its own (a hard one replayed, or drawn from the curriculum's ranges)
    env.SetTorqueBalanceScale(TorqueBalanceScale(tc, s.attempt, s.first_accurate));
    if (chained > 0) {
      ToFloat(env.ContinueNextCycle(), state);
    } else {
      dqn.EndEpisode();  // a chain stopped after its last completed cycle: truncated there
      const std::optional<int> hard =
          s.hard_plants.empty()
              ? std::nullopt
              : AttemptHardPlant(config, s.attempt, static_cast<int>(s.hard_plants.size()));
      plant = hard ? s.hard_plants[*hard] : AttemptVariation(config, s.attempt, s.randomize_width);
      task->plant->SetVariation(plant);
      if (gait_spread) env.SetGait(AttemptGait(config, s.attempt));
      ToFloat(env.Reset(), state);
    }
    for (;;) {
      // Act
      const int action = dqn.Act(state);
      // Step
      const sim2d::StepResult r = env.Step(action);
      if (live) live->PublishEnvFrame(env, r, s.attempt);
      ToFloat(r.state, next);
      // Store transition (a timeout or a completed cycle is a truncation: bootstrap from `next`;
      // a completed cycle the chain may go on from is not, yet: EndEpisode ends it if it stops)
      const bool goes_on = r.info.cycle_completed && chained + 1 < tc.chain_cycles;
      dqn.Remember(state, action, static_cast<float>(r.reward), next, r.terminal,
                   r.truncated && !goes_on);
      // Learn (the target network's sync happens inside)
      const float loss = dqn.Learn();
      if (!std::isnan(loss)) {
        loss_sum += loss;
        ++loss_count;
      }
      ++row.steps;
      ++s.total_steps;
      row.ret += r.reward;
      attempt_terms += r.info.terms;
      row.points_reached += r.info.reached ? 1 : 0;
      state.swap(next);
      if (r.done()) {
        chained = goes_on ? chained + 1 : 0;
        row.completed = r.info.cycle_completed;
        row.fail_cause = sim2d::ToString(r.info.fail_cause);
        ++s.fail_causes[static_cast<int>(r.info.fail_cause)];
        break;
      }
    }

    // Attempt accounting
    row.total_steps = s.total_steps;
    row.reward = attempt_terms.values();
    row.epsilon = dqn.epsilon();
    row.loss = loss_count > 0 ? loss_sum / loss_count : kNaN;
    s.streak = row.completed ? s.streak + 1 : 0;
    if (s.converged_at < 0 && s.streak >= tc.converge_window) {
      s.converged_at = s.attempt - tc.converge_window;
      spdlog::info("converged: {} attempts in a row completed after attempt {}", tc.converge_window,
                   s.converged_at);
    }
    window.push_back(row.completed);
    if (static_cast<int>(window.size()) > tc.converge_window) window.pop_front();

    // Curriculum and hard plants
    if (s.randomize_width < 1.0) {
      ++s.block_attempts;
      s.block_completed += row.completed ? 1 : 0;
      if (s.block_attempts == tc.randomize_widen_window) {
        if (s.block_completed >= tc.randomize_widen_completion * tc.randomize_widen_window) {
          s.randomize_width = std::min(1.0, s.randomize_width + tc.randomize_width_step);
          spdlog::info("randomization widened to {:.2f} of its ranges after attempt {}",
                       s.randomize_width, s.attempt);
        }
        s.block_attempts = s.block_completed = 0;
      }
    }
    if (tc.hard_plant_probability > 0 && !row.completed) {
      if (static_cast<int>(s.hard_plants.size()) < tc.hard_plant_memory) {
        s.hard_plants.push_back(plant);
      } else {
        s.hard_plants[s.hard_plants_next] = plant;
      }
      s.hard_plants_next = (s.hard_plants_next + 1) % tc.hard_plant_memory;
    }

    // Greedy evaluation keeps the best policy
    if (tc.eval_every_attempts > 0 && s.attempt % tc.eval_every_attempts == 0) {
      const EvalMetrics m = evaluate_and_keep_best();
      row.eval_completion = m.completion_rate;
      row.eval_rms_mm = m.tracking_rms_mm;
      stopped_by_callback = on_evaluation && !on_evaluation({s.attempt, v.completion, v.rms_mm,
                                                             m.torque_diff_nm, s.best_completion,
                                                             s.best_rms_mm, s.best_torque_diff_nm});
    }
    row.wall_s = wall_now();
    s.wall_s = row.wall_s;
    s.rows.push_back(row);
    if (live) {
      live->PublishAttempt({row.attempt, row.steps, row.total_steps, row.points_reached,
                            row.completed, row.ret, row.epsilon, row.loss, row.wall_s});
    }

    // Checkpoint
    if (s.attempt % tc.checkpoint_every_attempts == 0) save_last();

    // Log
    const double recent = std::count(window.begin(), window.end(), true) / double(window.size());
    progress.Update(
        s.attempt,
        fmt::format("completion {:.2f}  eps {:.3f}  {:.1f}k steps/s  best eval {:.2f}", recent,
                    dqn.epsilon(), s.total_steps / std::max(s.wall_s, 1e-9) / 1000.0,
                    std::max(s.best_completion, 0.0)));
    if (tc.stop_when_solved && s.converged_at >= 0 && s.last_eval_completion == 1.0) break;
    if (hw::StopRequested().load() || stopped_by_callback) break;
  }

  // The last policy competes with the best one seen (unless a stop was asked for: it is quick, or
  // the callback gave up on this run).
  const bool interrupted = hw::StopRequested().load();
  if (!interrupted && !stopped_by_callback) evaluate_and_keep_best();
  if (!interrupted && !stopped_by_callback && !s.finalists.empty()) {
    RegradeFinalists(config, suite, s.finalists, run_dir);
  }
  s.wall_s = wall_now();
  dqn.EndEpisode();  // a resumed run starts a new chain
  save_last();
  progress.Finish(s.attempt, fmt::format("{} attempts, {} steps, {:.1f} s{}", s.attempt,
                                         s.total_steps, s.wall_s,
                                         interrupted           ? ", interrupted"
                                         : stopped_by_callback ? ", stopped at an evaluation"
                                                               : ""));

  TrainResult result;
  result.interrupted = interrupted;
  result.stopped_by_callback = stopped_by_callback;
  result.best_completion = s.best_completion;
  result.best_rms_mm = s.best_rms_mm;
  result.best_torque_diff_nm = s.best_torque_diff_nm;
  result.attempts = s.attempt;
  result.steps = s.total_steps;
  result.wall_s = s.wall_s;
  if (s.converged_at >= 0) result.cycles_to_converge = s.converged_at;
  if (s.first_accurate >= 0) result.first_accurate_attempt = s.first_accurate;
  result.fail_causes = s.fail_causes;
  return result;
}

}  // namespace app::lab
