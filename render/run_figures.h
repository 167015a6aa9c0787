#pragma once
/// The paper-style figures of one run folder (docs/design.md §6): trajectory, torque and learning
/// curve, each written as NAME.png, NAME.svg and NAME.pdf (render.format) from one drawing, each
/// file atomically (a temporary name in the same folder, then rename).

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/plot_style.h"
#include "render/run_records.h"
#include "render/video.h"

namespace render {

/// What DrawRunFigures draws: the experiment file's `render` section.
struct RunFigureOptions {
  /// The slowest output by far: its encoder takes most of the figures' time.
  bool video{true};
  /// At 100 Hz control, 4 gives 25 fps real time, a film's rate.
  int video_every_n_steps{4};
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

/// What a run's files do not say and its figures show: the caller knows it.
struct RunContext {
  /// Where the evaluation ran, in the torque figure's title: "simulation", "emulator" or
  /// "real limb" (empty: not said).
  std::string source;
  /// Each motor's torque limit at its joint, N·m, drawn as ± lines (NaN: not drawn).
  std::array<double, 3> torque_limit_nm{kNaN, kNaN, kNaN};
  /// Asked before each figure and each video frame: true stops the drawing (DrawingStopped).
  /// Empty: never.
  std::function<bool()> stop_requested;
};

/// Reads RUN_DIR/{train,eval,gait}.csv and summary.json and writes RUN_DIR/figures/trajectory,
/// torque and learning_curve (in each format) and rollout.mp4 (rollout.avi if MP4 cannot be
/// written); the video's frame rate follows the run's control period. A missing train.csv (an
/// evaluation-only run) skips the learning curve, and then summary.json is optional.
/// @throws std::runtime_error naming the file and what is wrong (a missing column names it);
/// DrawingStopped when context.stop_requested says so (the figures written until then stay).
void DrawRunFigures(const std::string& run_dir, double control_period_s,
                    const RunFigureOptions& options = {}, const RunContext& context = {});

/// Lays out the run figures (trajectory, torque, learning curve) of a stand-in run at the sizes of
/// `options` and writes nothing, in milliseconds: sizes that leave a panel too small for its text
/// are found before a run trains, not after. The stand-in's numbers are as wide as a run's; a run
/// whose data make wider tick labels can still fail at its figures.
/// @throws PanelTooSmall naming the figure; base::InvalidField for a bad style.
void CheckRunFigureLayout(const RunFigureOptions& options);

/// Figures 3 and 4: the target gait (a light band), the endpoint's path and faded limb postures
/// in the rig frame W with the ground and the ramp (`postures_per_cycle` of one cycle: the first
/// with a ramp, else the first); every cycle walked out in the ground frame G (x_G = x_W +
/// ground_offset_m) with its postures; and the endpoint's distance from the gait path over time,
/// at the scale of the error, which the geometric panels cannot show. Equal aspect, mm axes. At
/// one column G spans the width above W and the error; at two, W and G share a row.
/// @throws std::runtime_error when eval is empty or a file cannot be written.
void DrawTrajectory(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                    const std::string& out, const PlotStyle& style = {});

/// Figures 5 and 6: the three motor torques over time with stance and swing shaded and the
/// motors' ± limits, and under them the differences |τi| − |τj| of the pairs the torque term of
/// the reward acts on (J1J2, J2J3, J1J3, docs/design.md §5). Each y range is fitted to its data;
/// a limit beyond the data is named instead of drawn.
/// @throws std::runtime_error when eval is empty or a file cannot be written.
void DrawTorque(const std::vector<EvalStep>& eval, const std::string& out,
                const std::string& title = "Motor torques",
                const std::array<double, 3>& limit_nm = {kNaN, kNaN, kNaN},
                const PlotStyle& style = {});

/// Learning curve against the attempt (bottom axis) and the environment steps (top axis): the
/// moving-window completion rate with the greedy evaluations' completion and ε; the return per
/// attempt; the greedy evaluations' tracking rms (when train.csv has it); the TD loss (log
/// scale). The convergence attempt is marked when there is one.
/// @throws std::runtime_error when train is empty, window < 1, or a file cannot be written.
void DrawLearningCurve(const std::vector<TrainAttempt>& train,
                       std::optional<int> cycles_to_converge, int window, const std::string& out,
                       const PlotStyle& style = {});

}  // namespace render
