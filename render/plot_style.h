#pragma once
/// The one look every gaitlab figure shares (docs/design.md §6). Its sizes and formats are keys of
/// the experiment file's `render` section (RunFigureOptions inlines them); the colours are not.
/// A figure is sized as printed: its width in mm (a journal column), type and lines in points
/// (1/72 in); `dpi` sets only the PNG's pixels. Video frames are sized in pixels.

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "base/fields.h"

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
  /// deficiencies. The first three are the motors J1 hip, J2 knee, J3 ankle: at least 3 entries
  /// (asserted where drawn).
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

  /// Which files a figure is written as, each beside the others (NAME.png, NAME.svg, NAME.pdf):
  /// one drawing, three back ends (docs/design.md §6).
  std::vector<std::string> format{"png", "svg", "pdf"};
  /// A journal column: 85 mm for one, 180 mm for two. Fonts and lines keep their sizes in pt, so a
  /// wider figure shows more, not bigger.
  double width_mm{85.0};
  /// The PNG's resolution (the SVG and the PDF have none); 300 px/in is a journal's minimum for
  /// line art.
  double dpi{300.0};
  /// Height of one row of panels: at one column a torque strip of 2.1 : 1.
  double panel_height_mm{40.0};
  /// 7 pt at print size: a journal's smallest readable type.
  double font_size_pt{7.0};
  double label_font_size_pt{7.5};
  double title_font_size_pt{8.0};
  double line_width_pt{0.9};
  double thin_line_pt{0.45};
  double marker_radius_pt{1.3};
  double padding_pt{3.0};
  double tick_length_pt{2.5};
  /// 1-2-5 steps may give a few more or fewer.
  int target_ticks{5};
  double posture_alpha{0.5};
  int postures_per_cycle{8};
  /// Made even for the encoder.
  int video_width_px{960};
  int video_height_px{540};

  /// The sizes and formats (the colours are not keys).
  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Choice("format", format, {"png", "svg", "pdf"},
             "files each figure is written as (NAME.png, .svg, .pdf)", base::Count{1, 3});
    v.Field("width_mm", width_mm, "mm", Range::Closed(40, 400),
            "figure width: 85 for one journal column, 180 for two");
    v.Field("dpi", dpi, "px/in", Range::Closed(50, 1200), "resolution of the PNG figures");
    v.Field("panel_height_mm", panel_height_mm, "mm", Range::Closed(15, 300),
            "height of one row of panels");
    v.Field("font_size_pt", font_size_pt, "pt", Range::Closed(4, 24),
            "size of tick labels, legends and table cells");
    v.Field("label_font_size_pt", label_font_size_pt, "pt", Range::Closed(4, 24),
            "size of axis titles and table headers");
    v.Field("title_font_size_pt", title_font_size_pt, "pt", Range::Closed(4, 30),
            "size of figure and panel titles");
    v.Field("line_width_pt", line_width_pt, "pt", Range::LeftOpen(0, 10), "data line width");
    v.Field("thin_line_pt", thin_line_pt, "pt", Range::LeftOpen(0, 5),
            "frame, tick and grid line width");
    v.Field("marker_radius_pt", marker_radius_pt, "pt", Range::LeftOpen(0, 10), "marker radius");
    v.Field("padding_pt", padding_pt, "pt", Range::Closed(0, 30),
            "space between text, frames and the figure edge");
    v.Field("tick_length_pt", tick_length_pt, "pt", Range::Closed(0, 15), "tick mark length");
    v.Field("target_ticks", target_ticks, "1", Range::Closed(2, 20),
            "intervals between ticks an axis aims for");
    v.Field("posture_alpha", posture_alpha, "1", Range::LeftOpen(0, 1),
            "opacity of the faded limb postures in the trajectory figure");
    v.Field("postures_per_cycle", postures_per_cycle, "1", Range::Closed(0, 100),
            "limb postures drawn per evaluation cycle in the trajectory figure");
    v.Field("video_width_px", video_width_px, "px", Range::Closed(160, 4000), "video frame width");
    v.Field("video_height_px", video_height_px, "px", Range::Closed(120, 4000),
            "video frame height");
  }
};

/// A figure's sizes (width, panel height) leave a panel too small for its text (fonts, padding):
/// in-range keys that do not fit together, the user's to fix.
class PanelTooSmall : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace render
