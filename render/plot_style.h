#pragma once
/// The one look every gaitlab figure shares (DESIGN §1, render). Every field is a key of the
/// experiment file's `render` section. Lengths are in output pixels at scale 1; `scale` multiplies
/// all of them, like a DPI setting, so a figure drawn at scale 2 is the same figure with twice the
/// pixels.

#include <array>
#include <cstdint>
#include <vector>

namespace render {

/// An sRGB colour, 0–255 per channel.
struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

struct PlotStyle {
  /// Series colours in order of use: Okabe–Ito, which stays distinct for the common colour-vision
  /// deficiencies. The first three are the motors J1 hip, J2 knee, J3 ankle. At least 3 entries.
  std::vector<Rgb> palette{{0, 114, 178}, {213, 94, 0},   {0, 158, 115}, {204, 121, 167},
                           {230, 159, 0}, {86, 180, 233}, {0, 0, 0},     {240, 228, 66}};
  /// Figure background. Any colour.
  Rgb background{255, 255, 255};
  /// Axis frame, ticks and text. Any colour.
  Rgb foreground{34, 34, 34};
  /// Grid lines. Any colour (keep it light).
  Rgb grid{226, 226, 226};
  /// The target gait drawn under the data. Any colour (light grey by default).
  Rgb gait{205, 205, 205};
  /// Shade of stance spans in time plots. Any colour (light).
  Rgb stance_shade{232, 232, 232};
  /// Shade of swing spans in time plots. Any colour (light).
  Rgb swing_shade{255, 247, 222};
  /// Ground line and ramp outline. Any colour.
  Rgb terrain{110, 90, 70};

  /// DPI-like factor on every length and on the output size. Range [0.5, 4].
  double scale = 1.0;
  /// Drawing resolution over output resolution; the image is drawn this many times larger and
  /// shrunk with area averaging, which smooths Hershey text and thin lines. Integer range [1, 4].
  int supersample = 2;
  /// Data line width, px. Range (0, 20].
  double line_width_px = 2.0;
  /// Frame, tick and grid line width, px. Range (0, 10].
  double thin_line_px = 1.0;
  /// Marker radius, px. Range (0, 20].
  double marker_radius_px = 3.0;
  /// Hershey font scale of tick labels and legends (OpenCV units: 1.0 ≈ 22 px cap height). Range
  /// [0.2, 3].
  double font_scale = 0.5;
  /// Font scale of axis titles relative to font_scale. Range [0.5, 3].
  double label_font_factor = 1.1;
  /// Font scale of panel and figure titles relative to font_scale. Range [0.5, 3].
  double title_font_factor = 1.3;
  /// Space between text, frames and the figure edge, px. Range [0, 100].
  double padding_px = 8.0;
  /// Tick mark length, px. Range [0, 30].
  double tick_length_px = 5.0;
  /// Intervals between ticks an axis aims for (1-2-5 steps may give a few more or fewer). Range
  /// [2, 20].
  int target_ticks = 6;
  /// Opacity of the faded limb postures in the trajectory figure. Range (0, 1].
  double posture_alpha = 0.5;
  /// Limb postures drawn per evaluation cycle in the trajectory figure. Range [0, 100].
  int postures_per_cycle = 8;
  /// Width of a single-panel figure (torque, learning-curve panel), px. Range [200, 8000].
  int panel_width_px = 900;
  /// Height of a single panel, px. Range [150, 8000].
  int panel_height_px = 380;
  /// Video frame width, px (made even for the encoder). Range [160, 4000].
  int video_width_px = 1280;
  /// Video frame height, px (made even for the encoder). Range [120, 4000].
  int video_height_px = 720;

  /// @throws std::invalid_argument naming the field (`render.KEY`) and its allowed range.
  void Validate() const;
};

}  // namespace render
