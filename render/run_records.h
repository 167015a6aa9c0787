#pragma once
/// Plain records of a run folder's files (docs/run-folder.md), as the figures need them, and their
/// readers. Only the columns a figure uses are read; other columns may come and go.

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace render {

/// Marks a missing number, as `nan` does in the CSV files.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A point in a plane frame, m.
struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

/// The ramp obstacle's shape in W (docs/design.md §3): a trapezoid standing on the ground from x0_m
/// to x0_m + base_m, with slopes of run_m horizontal each side. No ramp when x0_m is NaN.
struct RampShape {
  double x0_m = kNaN;     ///< base's rear corner, m (NaN: no ramp)
  double base_m = 0.0;    ///< base length, m
  double height_m = 0.0;  ///< height, m
  double run_m = 0.0;     ///< horizontal run of each slope, m

  bool present() const { return !std::isnan(x0_m) && base_m > 0.0 && height_m > 0.0; }
  /// The four corners in W, counter-clockwise from the rear base corner, m.
  std::array<Point2, 4> Corners() const;
};

/// One control step of the greedy evaluation (a row of eval.csv).
struct EvalStep {
  int cycle = 0;
  int step = 0;
  double t_s = 0.0;                  ///< time since the evaluation began, s
  bool stance = false;               ///< phase of the current target point
  Point2 target_W;                   ///< current target point, m
  std::array<Point2, 4> joints_W{};  ///< hip, knee, ankle, endpoint in W, m
  double ground_offset_m = 0.0;      ///< x_G = x_W + ground_offset_m
  std::array<double, 3> tau_nm{};    ///< motor torques J1, J2, J3, N·m
  double path_err_m = kNaN;          ///< distance from the endpoint to the gait path, m
  RampShape ramp;
};

/// One gait point (a row of gait.csv).
struct GaitPoint {
  int cycle = 0;
  int point = 0;
  Point2 p_W;  ///< m
  bool stance = false;
  double ground_offset_m = 0.0;
  RampShape ramp;
};

/// One training attempt (a row of train.csv).
struct TrainAttempt {
  int attempt = 0;
  long long total_steps = 0;
  int points_reached = 0;
  int points_per_cycle = 0;
  bool completed = false;
  double episode_return = kNaN;  ///< the attempt's summed reward (train.csv's `return`)
  double epsilon = 0.0;
  double loss = kNaN;             ///< NaN when no learning step ran
  double eval_completion = kNaN;  ///< NaN when no greedy evaluation ran
  /// The greedy evaluation's tracking rms, mm (column `eval_rms_mm`; NaN when no evaluation ran
  /// or the file has no such column).
  double eval_rms_mm = kNaN;
};

/// The parts of summary.json the figures show.
struct RunSummary {
  std::string name;
  std::optional<int> cycles_to_converge;
  double tracking_rms_mm = kNaN;
  double torque_diff_nm = kNaN;
  double completion_rate = kNaN;
  double load_kg = kNaN;
};

/// @throws std::runtime_error naming the file and, for a missing or malformed column, the column.
std::vector<EvalStep> ReadEvalCsv(const std::string& path);
/// @throws std::runtime_error naming the file and, for a missing or malformed column, the column.
std::vector<GaitPoint> ReadGaitCsv(const std::string& path);
/// @throws std::runtime_error naming the file and, for a missing or malformed column, the column.
std::vector<TrainAttempt> ReadTrainCsv(const std::string& path);
/// Missing optional keys stay at their defaults; `cycles_to_converge` must be present (null
/// allowed).
/// @throws std::runtime_error naming the file and what is wrong.
RunSummary ReadSummaryJson(const std::string& path);

}  // namespace render
