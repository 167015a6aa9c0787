#pragma once
/// Greedy evaluation (docs/design.md §5): runs a controller over gait cycles, chained while they
/// complete, and measures tracking, completion and torque difference; optionally logs eval.csv and
/// gait.csv rows.

#include <array>
#include <functional>

#include "app/lab/experiment.h"
#include "render/csv.h"
#include "sim2d/tracking_env.h"

namespace app::lab {

/// One control step of a controller: applies its command to the env and returns the step's result.
using ControllerStep =
    std::function<sim2d::StepResult(sim2d::TrackingEnv& env, const Eigen::VectorXd& state)>;

/// The evaluation metrics of docs/design.md §5 (summary.json's evaluation part).
struct EvalMetrics {
  int cycles = 0;                ///< cycles run
  int completed = 0;             ///< cycles completed
  double completion_rate = 0.0;  ///< completed / cycles
  double tracking_rms_mm = 0.0;  ///< endpoint to gait path, rms over every step, mm
  double tracking_max_mm = 0.0;  ///< its maximum, mm
  double torque_diff_nm = 0.0;   ///< mean over steps of the mean pair difference, N·m
  /// RMS over steps and motors of each torque minus its 50 ms moving mean, N·m: the servo's
  /// spikes, apart from the torque the gait needs.
  double torque_ripple_nm = 0.0;
  std::array<double, 3> torque_diff_pairs_nm{};  ///< [J1J2, J2J3, J1J3], N·m
  double steps_per_cycle = 0.0;  ///< mean control steps of the completed cycles (NaN if none)
  double cycle_time_s = 0.0;     ///< steps_per_cycle × control period, s
  long long steps = 0;           ///< steps run
};

/// Where an evaluation writes its per-step log; null members are skipped.
struct EvalLog {
  render::CsvWriter* eval_csv = nullptr;  ///< eval.csv rows (docs/run-folder.md)
  render::CsvWriter* gait_csv = nullptr;  ///< gait.csv rows
  int max_cycles = 0;                     ///< log only the first cycles
};

/// The column headers of eval.csv and gait.csv.
std::vector<std::string> EvalCsvHeader();
/// The reward terms' columns that close train.csv's and eval.csv's rows (and name them in Python's
/// info dict): `reward_<term>` in sim2d::RewardTerms::kNames' order.
std::vector<std::string> RewardColumns();
std::vector<std::string> GaitCsvHeader();

/// Runs `cycles` cycles: Reset, then ContinueNextCycle after each completed cycle and Reset after
/// each failure, and after `chain_cycles` cycles in a row (independent chains; 0: no limit).
/// `controller` is called once per control step.
EvalMetrics Evaluate(sim2d::TrackingEnv& env, const ControllerStep& controller, int cycles,
                     int chain_cycles, const EvalLog& log = {});

/// Evaluates `controller` on a fresh simulated limb of ForEvaluation(config) whose env and sensors
/// draw from `seed` (EvalSeed, ValidationSeed or SuiteSeed), as Evaluate does.
EvalMetrics EvaluateFresh(const ExperimentConfig& config, const ControllerStep& controller,
                          int cycles, int chain_cycles, std::uint64_t seed,
                          const EvalLog& log = {});

}  // namespace app::lab
