#include "app/lab/evaluate.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "app/lab/sim_task.h"

namespace app::lab {
namespace {

constexpr double kMm = 1000.0;
constexpr double kRippleWindow_s = 0.05;

int ContactBits(const sim2d::Contacts& c) {
  int bits = 0;
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    if (c.ground[i]) bits |= 1 << i;
    if (c.ramp[i]) bits |= 8 << i;
  }
  if (c.self) bits |= 64;
  return bits;
}

void AddRamp(render::CsvWriter& table, const std::optional<sim2d::RampGeometry>& ramp) {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  table.Add(ramp ? ramp->x0_m : kNone)
      .Add(ramp ? ramp->base_m : kNone)
      .Add(ramp ? ramp->height_m : kNone)
      .Add(ramp ? ramp->run_m : kNone);
}

void LogPlan(render::CsvWriter& gait, const sim2d::TrackingEnv& env, int cycle) {
  const auto& plan = env.plan();
  // The last point closes the cycle (it is point 0 of the next one): log points 0..N−1.
  for (std::size_t i = 0; i + 1 < plan.size(); ++i) {
    gait.Row()
        .Add(cycle)
        .Add(static_cast<int>(i))
        .Add(plan[i].p_W_m.x())
        .Add(plan[i].p_W_m.y())
        .Add(sim2d::ToString(plan[i].phase))
        .Add(env.cycle_ground_offset_m() + plan[i].ground_offset_m);
    AddRamp(gait, env.ramp());
  }
}

// Σ over steps and motors of (τ − its moving mean over 2·half + 1 steps)², the window cut at the
// episode's ends; the episode's torques are cleared.
double RippleSquares(std::vector<sim2d::JointVector>& episode, int half) {
  double sum = 0.0;
  const int n = static_cast<int>(episode.size());
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - half);
    const int hi = std::min(n - 1, i + half);
    sim2d::JointVector mean = sim2d::JointVector::Zero();
    for (int k = lo; k <= hi; ++k) mean += episode[k];
    mean /= hi - lo + 1;
    sum += (episode[i] - mean).squaredNorm();
  }
  episode.clear();
  return sum;
}

}  // namespace

std::vector<std::string> EvalCsvHeader() {
  std::vector<std::string> header{
      "cycle",      "step",    "t_s",      "phase",           "point",       "target_x_m",
      "target_y_m", "hip_x_m", "hip_y_m",  "knee_x_m",        "knee_y_m",    "ankle_x_m",
      "ankle_y_m",  "ee_x_m",  "ee_y_m",   "ground_offset_m", "path_err_m",  "q1_rad",
      "q2_rad",     "q3_rad",  "w1_rad_s", "w2_rad_s",        "w3_rad_s",    "tau1_nm",
      "tau2_nm",    "tau3_nm", "contact",  "ramp_x0_m",       "ramp_base_m", "ramp_height_m",
      "ramp_run_m", "reached", "done",     "fail_cause"};
  const std::vector<std::string> rewards = RewardColumns();
  header.insert(header.end(), rewards.begin(), rewards.end());
  return header;
}

std::vector<std::string> RewardColumns() {
  std::vector<std::string> columns;
  for (const char* term : sim2d::RewardTerms::kNames)
    columns.push_back(std::string("reward_") + term);
  return columns;
}

std::vector<std::string> GaitCsvHeader() {
  return {"cycle",           "point",     "x_m",         "y_m",           "phase",
          "ground_offset_m", "ramp_x0_m", "ramp_base_m", "ramp_height_m", "ramp_run_m"};
}

EvalMetrics Evaluate(sim2d::TrackingEnv& env, const ControllerStep& controller, int cycles,
                     int chain_cycles, const EvalLog& log) {
  EvalMetrics m;
  const double dt = env.limb().control_period_s();
  double sum_sq_err = 0.0;
  double sum_diff = 0.0;
  std::array<double, 3> sum_pairs{};
  long long completed_steps = 0;
  double t_s = 0.0;
  // The torque ripple's window: 50 ms, centred (5 steps at 100 Hz).
  const int ripple_half = std::max(0, static_cast<int>(std::lround(kRippleWindow_s / dt)) / 2);
  std::vector<sim2d::JointVector> episode_torques;
  double ripple_squares = 0.0;

  Eigen::VectorXd state = env.Reset();
  int chained = 0;  // cycles completed in a row since the last Reset
  for (int cycle = 0; cycle < cycles; ++cycle) {
    const bool logging = cycle < log.max_cycles;
    bool plan_logged = false;
    int steps = 0;
    for (;;) {
      const sim2d::StepResult r = controller(env, state);
      const sim2d::StepInfo& info = r.info;
      const sim2d::LimbState& limb = env.limb_state();
      ++steps;
      ++m.steps;
      t_s += dt;
      sum_sq_err += info.path_err_m * info.path_err_m;
      m.tracking_max_mm = std::max(m.tracking_max_mm, info.path_err_m * kMm);
      sum_diff += info.torque_diff_nm;
      for (int k = 0; k < 3; ++k) sum_pairs[k] += info.torque_diff_pairs_nm[k];
      episode_torques.push_back(info.tau_nm);

      if (logging && log.eval_csv != nullptr) {
        render::CsvWriter& t = *log.eval_csv;
        t.Row().Add(cycle).Add(info.step).Add(t_s).Add(sim2d::ToString(info.phase)).Add(info.point);
        t.Add(info.target_W_m.x()).Add(info.target_W_m.y());
        for (const Eigen::Vector2d& p : limb.p_W_m) t.Add(p.x()).Add(p.y());
        t.Add(info.ground_offset_m).Add(info.path_err_m);
        for (int j = 0; j < 3; ++j) t.Add(limb.q_rad[j]);
        for (int j = 0; j < 3; ++j) t.Add(limb.omega_rad_s[j]);
        for (int j = 0; j < 3; ++j) t.Add(info.tau_nm[j]);
        t.Add(ContactBits(info.contacts));
        AddRamp(t, env.ramp());
        t.Add(info.reached ? 1 : 0).Add(r.done() ? 1 : 0).Add(sim2d::ToString(info.fail_cause));
        for (const double term : info.terms.values()) t.Add(term);
      }
      // The plan is final for the cycle once its last step ran (the ramp re-plans it mid-cycle).
      if (r.done()) {
        if (logging && log.gait_csv != nullptr && !plan_logged) {
          LogPlan(*log.gait_csv, env, cycle);
          plan_logged = true;
        }
        if (info.cycle_completed) {
          ++m.completed;
          completed_steps += steps;
          const bool chain_ends = chain_cycles > 0 && ++chained == chain_cycles;
          if (chain_ends) {
            ripple_squares += RippleSquares(episode_torques, ripple_half);
            chained = 0;
          }
          if (cycle + 1 < cycles) state = chain_ends ? env.Reset() : env.ContinueNextCycle();
        } else {
          chained = 0;
          ripple_squares += RippleSquares(episode_torques, ripple_half);
          state = cycle + 1 < cycles ? env.Reset() : state;
        }
        break;
      }
      state = r.state;
    }
  }
  ripple_squares += RippleSquares(episode_torques, ripple_half);
  m.cycles = cycles;
  m.completion_rate = cycles > 0 ? double(m.completed) / cycles : 0.0;
  const double n = std::max<long long>(m.steps, 1);
  m.torque_ripple_nm = std::sqrt(ripple_squares / (sim2d::kNumJoints * n));
  m.tracking_rms_mm = std::sqrt(sum_sq_err / n) * kMm;
  m.torque_diff_nm = sum_diff / n;
  for (int k = 0; k < 3; ++k) m.torque_diff_pairs_nm[k] = sum_pairs[k] / n;
  m.steps_per_cycle = m.completed > 0 ? double(completed_steps) / m.completed
                                      : std::numeric_limits<double>::quiet_NaN();
  m.cycle_time_s = m.steps_per_cycle * dt;
  return m;
}

EvalMetrics EvaluateFresh(const ExperimentConfig& config, const ControllerStep& controller,
                          int cycles, int chain_cycles, std::uint64_t seed, const EvalLog& log) {
  SimTask task(ForEvaluation(config), seed);
  return Evaluate(task.env, controller, cycles, chain_cycles, log);
}

}  // namespace app::lab
