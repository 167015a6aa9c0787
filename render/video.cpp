#include "render/video.h"

// The rollout video: one frame per few control steps of the greedy evaluation, at real time.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "base/files.h"
#include "render/canvas.h"
#include "render/figure_common.h"

namespace render {

using detail::Figure;
using detail::kMmPerM;
using detail::kPtPerMm;
using detail::Panel;

namespace {

constexpr double kLimbViewFraction = 0.62;   // share of the frame width given to the limb
constexpr double kLimbWidthFactor = 2.5;     // limb link width, in data line widths
constexpr double kJointRadiusFactor = 1.6;   // joint circle radius, in marker radii
constexpr double kTargetRadiusFactor = 2.2;  // target ring radius, in marker radii
constexpr double kBarHalfWidth = 0.3;        // torque bar half width, in category spacings
constexpr double kHeadroom = 0.05;           // margin around the limb, share of the view's size
constexpr double kBelowGround = 0.5;         // view below the ground line, share of the margin
constexpr double kMinTorqueScaleNm = 1e-3;   // torque bar scale when every torque is 0
constexpr double kGaitWidthFactor = 2.5;     // gait band width, in data line widths
constexpr double kCategoryRoom = 1.5;        // category label needs this share of its slot
// A frame is laid out as a two-column figure this wide, whatever its pixels: text and lines keep
// their proportions at every frame size.
constexpr double kFrameWidthMm = 140.0;
constexpr int kMinFramePx = 16;  // EncodeRolloutFrameJpeg's size bounds
constexpr int kMaxFramePx = 4000;

struct Codec {
  const char* fourcc;
  const char* extension;
  int api;  // videoio backend
};
// H.264 plays everywhere (browsers included); MPEG-4 part 2 is the fallback for builds without
// libx264; MJPG in AVI always works with OpenCV's built-in writer.
constexpr Codec kCodecs[] = {{"avc1", ".mp4", cv::CAP_FFMPEG},
                             {"mp4v", ".mp4", cv::CAP_FFMPEG},
                             {"MJPG", ".avi", cv::CAP_ANY}};

int Even(double v) {
  return 2 * static_cast<int>(std::lround(v / 2));
}

RolloutView ComputeView(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                        int target_ticks) {
  double x_lo = 1e300, x_hi = -1e300, y_hi = 0, tau = 0;
  auto add = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x_lo = std::min(x_lo, x);
    x_hi = std::max(x_hi, x);
    y_hi = std::max(y_hi, y);
  };
  for (const EvalStep& s : eval) {
    for (const Point2& p : s.joints_W) add(p.x, p.y);
    if (s.ramp.present()) {
      for (const Point2& c : s.ramp.Corners()) add(c.x, c.y);
    }
    for (double t : s.tau_nm) {
      if (std::isfinite(t)) tau = std::max(tau, std::abs(t));
    }
  }
  for (const GaitPoint& g : gait) add(g.p_W.x, g.p_W.y);
  if (!(x_lo < x_hi)) {
    x_lo = -1;
    x_hi = 1;
  }
  // Exact limits with a small margin, as in the trajectory figure: a 1-2-5 rounding of the y range
  // can leave a fifth of the frame empty.
  const double margin = kHeadroom * std::max(x_hi - x_lo, y_hi);
  const auto tt =
      detail::NiceTicks(0.0, std::max(tau * (1 + kHeadroom), kMinTorqueScaleNm), target_ticks);
  return {(x_lo - margin) * kMmPerM, (x_hi + margin) * kMmPerM, -margin * kBelowGround * kMmPerM,
          (y_hi + margin) * kMmPerM, tt.values.back()};
}

// What DrawFrame draws: the parts that stay through a cycle (text, axes, the gait, the terrain),
// the parts that move, or both. A video draws the first once a cycle and copies it under each
// frame's moving parts: most of a frame's drawing is its text.
enum class Layer { kStill, kMoving, kBoth };

void DrawFrame(Figure& fig, const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
               size_t index, const RolloutView& view, size_t cycle_begin, Layer layer) {
  const bool still = layer != Layer::kMoving, moving = layer != Layer::kStill;
  const PlotStyle& st = fig.style();
  const EvalStep& s = eval[index];
  const double w = fig.width_pt(), h = fig.height_pt();
  const double top = detail::HeaderHeight(st, "t", {}, w);
  if (moving) {
    char stamp[128];
    std::snprintf(stamp, sizeof stamp, "t = %.2f s    cycle %d    %s", s.t_s, s.cycle,
                  s.stance ? "stance" : "swing");
    fig.DrawTitle(stamp);
  }

  // The limb in W.
  Panel limb(fig, {0, top, w * kLimbViewFraction, h - top});
  limb.SetXLabel("$x_W$ (mm)");
  limb.SetYLabel("$y$ (mm)");
  limb.SetXLimits(view.x_lo_mm, view.x_hi_mm);
  limb.SetYLimits(view.y_lo_mm, view.y_hi_mm);
  limb.SetEqualAspect(true);
  limb.AddLegend({"gait", st.gait, detail::LegendKind::kLine, kGaitWidthFactor});
  limb.AddLegend({"endpoint path", st.palette[0], detail::LegendKind::kLine});
  limb.AddLegend({"target", st.palette[1], detail::LegendKind::kMarker});
  if (still) {
    limb.Layout();
    detail::DrawRamp(limb, s.ramp, 0.0, st);
    limb.HLine(0.0, st.terrain, st.line_width_pt);
    std::vector<double> gx, gy;
    for (const GaitPoint& g : gait) {
      if (g.cycle != s.cycle) continue;
      gx.push_back(g.p_W.x * kMmPerM);
      gy.push_back(g.p_W.y * kMmPerM);
    }
    limb.Line(gx, gy, st.gait, st.line_width_pt * kGaitWidthFactor);
  } else {
    limb.Place();
  }
  if (moving) {
    std::vector<double> tx, ty;
    for (size_t i = cycle_begin; i <= index; ++i) {
      tx.push_back(eval[i].joints_W[3].x * kMmPerM);
      ty.push_back(eval[i].joints_W[3].y * kMmPerM);
    }
    limb.Line(tx, ty, st.palette[0], st.line_width_pt);
    std::vector<double> lx, ly;
    for (const Point2& p : s.joints_W) {
      lx.push_back(p.x * kMmPerM);
      ly.push_back(p.y * kMmPerM);
    }
    limb.Line(lx, ly, st.foreground, st.line_width_pt * kLimbWidthFactor);
    limb.Markers(lx, ly, st.foreground, st.marker_radius_pt * kJointRadiusFactor);
    limb.Markers({s.target_W.x * kMmPerM}, {s.target_W.y * kMmPerM}, st.palette[1],
                 st.marker_radius_pt * kTargetRadiusFactor, /*filled=*/false);
  }
  if (still) limb.Finish();

  // A torque bar per motor on one fixed scale.
  Panel bars(fig, {w * kLimbViewFraction, top, w * (1 - kLimbViewFraction), h - top});
  bars.SetTitle("motor torque");
  bars.SetYLabel("torque (N\u00B7m)");
  // Long motor names when there is room for them, else the joint numbers.
  const double slot = w * (1 - kLimbViewFraction) / 3;
  const bool room = fig.TextSize("J3 ankle", detail::TextRole::kBody).width * kCategoryRoom < slot;
  bars.SetCategories(room ? std::vector<std::string>{"J1 hip", "J2 knee", "J3 ankle"}
                          : std::vector<std::string>{"J1", "J2", "J3"});
  bars.SetYLimits(-view.tau_max_nm, view.tau_max_nm);
  if (still) {
    bars.Layout();
  } else {
    bars.Place();
  }
  if (moving) {
    for (int j = 0; j < 3; ++j) {
      if (!std::isfinite(s.tau_nm[j])) continue;
      bars.Rect(j - kBarHalfWidth, 0.0, j + kBarHalfWidth, s.tau_nm[j], st.palette[j],
                st.foreground, st.thin_line_pt);
    }
  }
  bars.HLine(0.0, st.foreground, st.thin_line_pt);
  if (still) bars.Finish();
}

// A frame's page: laid out as a two-column figure, at width × height pixels.
Figure FramePage(const PlotStyle& style, int width, int height) {
  const double width_pt = kFrameWidthMm * kPtPerMm;
  return Figure(width_pt, width_pt * height / width, style, width / width_pt);
}

// The frame's pixels (BGR), exactly width × height.
cv::Mat FramePixels(Figure& fig, const PlotStyle& style, int width, int height) {
  const detail::RasterSurface& raster = fig.raster();
  const cv::Mat bgrx(raster.height_px(), raster.width_px(), CV_8UC4,
                     const_cast<std::uint8_t*>(raster.bgrx()), raster.stride_bytes());
  cv::Mat frame(height, width, CV_8UC3,
                cv::Scalar(style.background.b, style.background.g, style.background.r));
  const cv::Rect common(0, 0, std::min(width, bgrx.cols), std::min(height, bgrx.rows));
  cv::cvtColor(bgrx(common), frame(common), cv::COLOR_BGRA2BGR);
  return frame;
}

// The frame of step `index` at exactly width × height pixels (BGR), the view fixed by `view`.
cv::Mat FrameImage(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                   size_t index, const RolloutView& view, size_t cycle_begin,
                   const PlotStyle& style, int width, int height) {
  Figure fig = FramePage(style, width, height);
  DrawFrame(fig, eval, gait, index, view, cycle_begin, Layer::kBoth);
  return FramePixels(fig, style, width, height);
}

}  // namespace

std::string WriteRolloutVideo(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                              const std::string& out_mp4, int every_n_steps,
                              double control_period_s, const PlotStyle& style,
                              const std::function<bool()>& stop_requested) {
  if (eval.empty()) throw std::runtime_error(out_mp4 + ": no evaluation steps to draw");
  if (every_n_steps < 1 || !(control_period_s > 0)) {
    throw std::invalid_argument(out_mp4 + ": every_n_steps = " + std::to_string(every_n_steps) +
                                " and control_period_s = " + std::to_string(control_period_s) +
                                ": expected at least 1 and above 0");
  }
  base::Check(style, "render");
  const int width = Even(style.video_width_px);
  const int height = Even(style.video_height_px);
  const double fps = 1.0 / (every_n_steps * control_period_s);
  detail::EnsureParentFolder(out_mp4);

  const std::filesystem::path mp4(out_mp4);
  cv::VideoWriter writer;
  std::string path, tmp;
  for (const Codec& codec : kCodecs) {
    path = std::filesystem::path(mp4).replace_extension(codec.extension).string();
    tmp = base::TemporaryPath(path).string();
    const int fourcc =
        cv::VideoWriter::fourcc(codec.fourcc[0], codec.fourcc[1], codec.fourcc[2], codec.fourcc[3]);
    try {
      if (writer.open(tmp, codec.api, fourcc, fps, cv::Size(width, height))) break;
    } catch (const cv::Exception&) {
      // An encoder missing from this OpenCV build: try the next one.
    }
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
  }
  if (!writer.isOpened()) {
    throw std::runtime_error(out_mp4 + ": no video writer opens (tried avc1, mp4v, MJPG)");
  }

  const auto cycles = detail::CycleRanges(eval);
  const RolloutView view = ComputeView(eval, gait, style.target_ticks);
  Figure still = FramePage(style, width, height), frame = FramePage(style, width, height);
  size_t cycle = 0, still_cycle = cycles.size();
  for (size_t i = 0; i < eval.size(); i += every_n_steps) {
    if (stop_requested && stop_requested()) {
      writer.release();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw DrawingStopped(out_mp4 + ": stopped at step " + std::to_string(i) + " of " +
                           std::to_string(eval.size()));
    }
    while (cycle + 1 < cycles.size() && i >= cycles[cycle].second) ++cycle;
    if (still_cycle != cycle) {  // a new cycle: its gait, its ramp
      still = FramePage(style, width, height);
      DrawFrame(still, eval, gait, i, view, cycles[cycle].first, Layer::kStill);
      still_cycle = cycle;
    }
    frame.raster().CopyPixelsFrom(still.raster());
    DrawFrame(frame, eval, gait, i, view, cycles[cycle].first, Layer::kMoving);
    writer.write(FramePixels(frame, style, width, height));
  }
  writer.release();
  base::CommitFile(tmp, path);
  return path;
}

RolloutView RolloutView::Union(const RolloutView& a, const RolloutView& b) {
  return {std::min(a.x_lo_mm, b.x_lo_mm), std::max(a.x_hi_mm, b.x_hi_mm),
          std::min(a.y_lo_mm, b.y_lo_mm), std::max(a.y_hi_mm, b.y_hi_mm),
          std::max(a.tau_max_nm, b.tau_max_nm)};
}

RolloutView ComputeRolloutView(const std::vector<EvalStep>& eval,
                               const std::vector<GaitPoint>& gait, const PlotStyle& style) {
  return ComputeView(eval, gait, style.target_ticks);
}

std::vector<std::uint8_t> EncodeRolloutFrameJpeg(const std::vector<EvalStep>& eval,
                                                 const std::vector<GaitPoint>& gait,
                                                 std::size_t index, std::size_t trail_begin,
                                                 const RolloutView& view, int width_px,
                                                 int height_px, int quality,
                                                 const PlotStyle& style) {
  if (index >= eval.size() || trail_begin > index) {
    throw std::invalid_argument("rollout frame: step " + std::to_string(index) + " from " +
                                std::to_string(trail_begin) + " of " + std::to_string(eval.size()) +
                                " steps");
  }
  if (width_px < kMinFramePx || width_px > kMaxFramePx || height_px < kMinFramePx ||
      height_px > kMaxFramePx || quality < 1 || quality > 100) {
    throw std::invalid_argument("rollout frame: " + std::to_string(width_px) + " x " +
                                std::to_string(height_px) + " px at quality " +
                                std::to_string(quality) + ": expected 16-4000 px and 1-100");
  }
  base::Check(style, "render");
  const cv::Mat frame =
      FrameImage(eval, gait, index, view, trail_begin, style, width_px, height_px);
  std::vector<std::uint8_t> jpeg;
  if (!cv::imencode(".jpg", frame, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw std::runtime_error("rollout frame: the JPEG encoder failed");
  }
  return jpeg;
}

RgbImage DrawRolloutFrame(const std::vector<EvalStep>& eval, const std::vector<GaitPoint>& gait,
                          size_t index, const PlotStyle& style) {
  if (index >= eval.size()) {
    throw std::invalid_argument("rollout frame: step " + std::to_string(index) + " of " +
                                std::to_string(eval.size()) + " evaluation steps");
  }
  // As the video draws it: the view fitted to every step given.
  base::Check(style, "render");
  const int width = Even(style.video_width_px);
  const int height = Even(style.video_height_px);
  size_t cycle_begin = index;
  while (cycle_begin > 0 && eval[cycle_begin - 1].cycle == eval[index].cycle) --cycle_begin;
  const cv::Mat bgr = FrameImage(eval, gait, index, ComputeView(eval, gait, style.target_ticks),
                                 cycle_begin, style, width, height);
  RgbImage image;
  image.width_px = width;
  image.height_px = height;
  image.rgb.resize(static_cast<size_t>(width) * height * 3);
  cv::Mat rgb(height, width, CV_8UC3, image.rgb.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return image;
}

}  // namespace render
