#pragma once
/// The rollout video of a run folder (docs/design.md §6) and its single frames for a live viewer.
/// The video is MP4 (H.264, or MPEG-4 part 2 where no H.264 encoder is available) with an MJPG AVI
/// fallback, written atomically (a temporary name in the same folder, then rename).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/plot_style.h"
#include "render/run_records.h"

namespace render {

/// A figure or the video was cut short because a stop was requested (SIGINT, the live page's
/// STOP): what was being drawn is not written.
class DrawingStopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The rollout video: the limb, the gait, the target, the ramp, a torque bar per motor and the
/// time, one frame per `every_n_steps` control steps at real time (fps = 1 / (every_n_steps ·
/// period)). Tries H.264 (`avc1`) then MPEG-4 (`mp4v`) into out_mp4; if neither opens, writes MJPG
/// into the same name with `.avi`.
/// @return the path written (out_mp4 or its .avi sibling).
/// @throws std::runtime_error when eval is empty, the arguments are out of range, or no writer
/// opens.
/// `stop_requested` (when given) is asked before each frame: true ends the video there, leaves no
/// file and throws DrawingStopped.
std::string WriteRolloutVideo(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                              const std::string& out_mp4, int every_n_steps,
                              double control_period_s, const PlotStyle& style = {},
                              const std::function<bool()>& stop_requested = {});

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

}  // namespace render
