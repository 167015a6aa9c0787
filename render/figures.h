#pragma once
/// The paper-style figures of a run folder and of comparisons across runs (docs/design.md §6).
/// Every function takes plain records or file paths and writes its file atomically (a temporary
/// name in the same folder, then rename). Figures are PNG; the rollout video is MP4 (H.264, or
/// MPEG-4 part 2 where no H.264 encoder is available) with an MJPG AVI fallback.

#include <cstddef>
#include <cstdint>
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

/// The rollout video: the limb, the gait, the target, the ramp, a torque bar per motor and the
/// time, one frame per `every_n_steps` control steps at real time (fps = 1 / (every_n_steps ·
/// period)). Tries H.264 (`avc1`) then MPEG-4 (`mp4v`) into out_mp4; if neither opens, writes MJPG
/// into the same name with `.avi`.
/// @return the path written (out_mp4 or its .avi sibling).
/// @throws std::runtime_error when eval is empty, the arguments are out of range, or no writer
/// opens.
std::string WriteRolloutVideo(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                              const std::string& out_mp4, int every_n_steps,
                              double control_period_s, const PlotStyle& style = {});

/// The fixed limits of a rollout frame, so the picture does not jump from frame to frame: the limb
/// view in W (mm) and the torque bars' scale (N·m).
struct RolloutView {
  double x_lo_mm = -1.0;
  double x_hi_mm = 1.0;
  double y_lo_mm = -1.0;
  double y_hi_mm = 1.0;
  double tau_max_nm = 1.0;

  /// The smallest view that holds both (a live view grows, it never shrinks).
  static RolloutView Union(const RolloutView& a, const RolloutView& b);
};

/// The view the rollout video uses for `eval` and `gait`: every joint, ramp corner and gait point
/// with a small margin, and the largest torque on a 1-2-5 scale.
RolloutView ComputeRolloutView(const std::vector<EvalStep>& eval,
                               const std::vector<GaitPoint>& gait, const PlotStyle& style = {});

/// One frame of the rollout video as JPEG bytes (`gaitlab … --live` serves it): eval[index] drawn
/// as WriteRolloutVideo draws it, the endpoint's path from eval[trail_begin], the gait points of
/// that step's cycle, in `view`, width_px × height_px at the style's scale.
/// @throws std::invalid_argument for an index out of range, trail_begin past index, a size outside
/// [16, 4000] px or a quality outside [1, 100]; std::runtime_error when encoding fails.
std::vector<std::uint8_t> EncodeRolloutFrameJpeg(const std::vector<EvalStep>& eval,
                                                 const std::vector<GaitPoint>& gait,
                                                 std::size_t index, std::size_t trail_begin,
                                                 const RolloutView& view, int width_px,
                                                 int height_px, int quality,
                                                 const PlotStyle& style = {});

/// An image in memory: rows top to bottom, 3 bytes (R, G, B) a pixel.
struct RgbImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> rgb;  ///< height_px × width_px × 3
};

/// One frame of the rollout video, the picture of step `index` (its cycle's path so far), for a
/// live viewer (the Python module's `Env.render()`). Its view fits every step and point given,
/// as the video's does, and its size is the video's (render.video_width_px × video_height_px).
/// @throws std::invalid_argument when index is not a step of eval; base::InvalidField for a bad
/// style.
RgbImage DrawRolloutFrame(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                          size_t index, const PlotStyle& style = {});

/// Two or more runs' torques stacked with one shared time axis, each panel titled with its label
/// and all on one torque scale, so the panels compare by eye (the paper's Figures 5 vs 6).
/// @throws std::runtime_error when the counts differ, a run's eval.csv is bad, or on a write error.
void DrawTorqueComparison(const std::vector<std::string>& run_dirs,
                          const std::vector<std::string>& labels, const std::string& out_png,
                          const PlotStyle& style = {});

/// A grouped bar chart: for each group (x category) one bar per series, the mean over seeds with an
/// error bar of ± one standard deviation, and every seed's value as a dot.
struct GroupedBars {
  std::string title;
  std::string x_label;
  std::string y_label;  ///< with its unit, e.g. "torque difference (N·m)"
  std::vector<std::string> groups;
  std::vector<std::string> series;
  /// values[group][series][seed]; NaN seeds are skipped, an empty list draws no bar.
  std::vector<std::vector<std::vector<double>>> values;
};
/// @throws std::invalid_argument when the shape of values does not match groups × series;
/// std::runtime_error on a write error.
void DrawGroupedBars(const GroupedBars& bars, const std::string& out_png,
                     const PlotStyle& style = {});

/// A table rendered as an image: a header row and rows of text. A column whose cells all parse as
/// numbers (a trailing unit or "± sd" allowed; "n/a", "-", "nan" count as missing) is right-aligned
/// with its header; other columns are left-aligned.
struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
/// @throws std::invalid_argument when a row is longer than the header; std::runtime_error on a
/// write error.
void DrawTable(const Table& table, const std::string& out_png, const PlotStyle& style = {});

/// Figure 2: one or more gait.csv files drawn in W with the ground and any ramp, without training.
/// @throws std::runtime_error naming a bad file; std::invalid_argument when the counts differ.
void DrawGaits(const std::vector<std::string>& gait_csvs, const std::vector<std::string>& labels,
               const std::string& out_png, const PlotStyle& style = {});

}  // namespace render
