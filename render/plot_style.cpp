#include "render/plot_style.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace render {
namespace {

void Require(bool ok, const std::string& field, double value, const std::string& allowed) {
  if (ok) return;
  std::ostringstream msg;
  msg << field << " = " << value << " is out of range: expected " << allowed;
  throw std::invalid_argument(msg.str());
}

bool In(double v, double lo, double hi) {
  return v >= lo && v <= hi;
}
bool InOpen(double v, double lo, double hi) {
  return v > lo && v <= hi;
}

}  // namespace

void PlotStyle::Validate() const {
  if (palette.size() < 3) {
    throw std::invalid_argument("render.palette has " + std::to_string(palette.size()) +
                                " colours: expected at least 3 (one per motor)");
  }
  Require(In(scale, 0.5, 4), "render.scale", scale, "[0.5, 4]");
  Require(In(supersample, 1, 4), "render.supersample", supersample, "an integer in [1, 4]");
  Require(InOpen(line_width_px, 0, 20), "render.line_width_px", line_width_px, "(0, 20] px");
  Require(InOpen(thin_line_px, 0, 10), "render.thin_line_px", thin_line_px, "(0, 10] px");
  Require(InOpen(marker_radius_px, 0, 20), "render.marker_radius_px", marker_radius_px,
          "(0, 20] px");
  Require(In(font_scale, 0.2, 3), "render.font_scale", font_scale, "[0.2, 3]");
  Require(In(label_font_factor, 0.5, 3), "render.label_font_factor", label_font_factor, "[0.5, 3]");
  Require(In(title_font_factor, 0.5, 3), "render.title_font_factor", title_font_factor, "[0.5, 3]");
  Require(In(padding_px, 0, 100), "render.padding_px", padding_px, "[0, 100] px");
  Require(In(tick_length_px, 0, 30), "render.tick_length_px", tick_length_px, "[0, 30] px");
  Require(In(target_ticks, 2, 20), "render.target_ticks", target_ticks, "an integer in [2, 20]");
  Require(InOpen(posture_alpha, 0, 1), "render.posture_alpha", posture_alpha, "(0, 1]");
  Require(In(postures_per_cycle, 0, 100), "render.postures_per_cycle", postures_per_cycle,
          "an integer in [0, 100]");
  Require(In(panel_width_px, 200, 8000), "render.panel_width_px", panel_width_px, "[200, 8000] px");
  Require(In(panel_height_px, 150, 8000), "render.panel_height_px", panel_height_px,
          "[150, 8000] px");
  Require(In(video_width_px, 160, 4000), "render.video_width_px", video_width_px, "[160, 4000] px");
  Require(In(video_height_px, 120, 4000), "render.video_height_px", video_height_px,
          "[120, 4000] px");
}

}  // namespace render
