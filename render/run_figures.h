#pragma once
/// The paper-style figures of one run folder (docs/design.md §6): trajectory, torque and learning
/// curve, PNG, each written atomically (a temporary name in the same folder, then rename).

#include <optional>
#include <string>
#include <vector>

#include "render/plot_style.h"
#include "render/run_records.h"

namespace render {

/// What DrawRunFigures draws: the experiment file's `render` section.
struct RunFigureOptions {
  /// The slowest figure by far.
  bool video{true};
  /// At 100 Hz control, 2 gives 50 fps real time.
  int video_every_n_steps{2};
  int learning_window{20};
  PlotStyle style;

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Flag("video", video, "render figures/rollout.mp4");
    v.Field("video_every_n_steps", video_every_n_steps, "1", Range::Closed(1, 100),
            "one video frame every this many control steps");
    v.Field("learning_window", learning_window, "1", Range::Closed(1, 100000),
            "attempts in the learning curve's moving completion window");
    v.Inline(style);
  }
};

/// Reads RUN_DIR/{train,eval,gait}.csv and summary.json and writes RUN_DIR/figures/trajectory.png,
/// torque.png, learning_curve.png and rollout.mp4 (rollout.avi if MP4 cannot be written); the
/// video's frame rate follows the run's control period. A missing train.csv (an evaluation-only
/// run) skips the learning curve, and then summary.json is optional.
/// @throws std::runtime_error naming the file and what is wrong (a missing column names it).
void DrawRunFigures(const std::string& run_dir, double control_period_s,
                    const RunFigureOptions& options = {});

/// Figures 3 and 4: left, the target gait (a light band), the endpoint's path and faded limb
/// postures (`postures_per_cycle` of one cycle: the first with a ramp, else the first) in the rig
/// frame W with the ground and the ramp; right, every cycle walked out in the ground frame G
/// (x_G = x_W + ground_offset_m) with its postures. Equal aspect, mm axes. Its height is 1.6 panel
/// heights, its width follows the data's aspect.
/// @throws std::runtime_error when eval is empty or the file cannot be written.
void DrawTrajectory(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                    const std::string& out_png, const PlotStyle& style = {});

/// Figures 5 and 6: the three motor torques over time with stance and swing shaded.
/// @throws std::runtime_error when eval is empty or the file cannot be written.
void DrawTorque(const std::vector<EvalStep>& eval, const std::string& out_png,
                const std::string& title = "Motor torques", const PlotStyle& style = {});

/// Learning curve: moving-window completion rate (with the greedy evaluations), points reached per
/// attempt, ε, and the TD loss (log scale); the convergence attempt marked when there is one.
/// @throws std::runtime_error when train is empty, window < 1, or the file cannot be written.
void DrawLearningCurve(const std::vector<TrainAttempt>& train,
                       std::optional<int> cycles_to_converge, int window,
                       const std::string& out_png, const PlotStyle& style = {});

}  // namespace render
