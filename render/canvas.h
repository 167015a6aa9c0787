#pragma once
/// Internal to render (and its tests): the immediate-mode plot canvas. No third-party type appears
/// here; cairo stays in the back ends (surface.h).
///
/// A Figure is a page of width × height points. Every drawing call goes to one back end per output
/// format (PNG, SVG, PDF: style.format), so the three files are one drawing. A Panel is one set of
/// axes inside it: give it data bounds (or fixed limits), labels and legend entries, call Layout()
/// (which fixes the ticks, the margins and the data→page mapping and draws the grid), draw data,
/// then Finish() (frame, ticks, text, legend). Every length is in points; text is markup
/// (text.h: "$x_W$ (mm)").

#include <memory>
#include <string>
#include <vector>

#include "render/plot_style.h"
#include "render/surface.h"

namespace render::detail {

inline constexpr double kPtPerMm = 72.0 / 25.4;
inline constexpr double kPtPerInch = 72.0;

/// Tick positions of one axis.
struct Ticks {
  std::vector<double> values;
  double step = 0.0;  ///< spacing of linear ticks (0 for log ticks)
  int decimals = 0;   ///< digits after the point the labels need
};

/// The smallest 1-2-5 × 10^k step not below raw (raw > 0).
double NiceStep(double raw);
/// The 1-2-5 step that splits span into target_intervals + 1 intervals or fewer, the most of them.
double StepFor(double span, int target_intervals);
/// Linear ticks on a 1-2-5 step, about target_intervals apart, whose first tick is ≤ lo and last ≥
/// hi (lo < hi, both finite).
Ticks NiceTicks(double lo, double hi, int target_intervals);
/// Ticks with the given step that lie inside [lo, hi].
Ticks TicksInside(double lo, double hi, double step);
/// Decade ticks 10^k covering [lo, hi] (0 < lo < hi); with 1, 2, 5 multiples when the range spans
/// less than two decades.
Ticks LogTicks(double lo, double hi);

/// A linear axis's ticks and limits.
struct AxisLayout {
  Ticks ticks;
  double lo = 0.0;
  double hi = 1.0;
};
/// A linear axis over the data range [lo, hi]: ticks inside it when `fixed` (the limits are the
/// range), else nice ticks whose ends become the limits.
AxisLayout LinearAxis(double lo, double hi, int target_intervals, bool fixed);
/// A tick label: fixed with `decimals` digits, "-0" shown as "0", the minus sign a real one (−).
std::string FormatTick(double value, int decimals);
/// A log-axis tick label: plain for 1e-3 … 1e4, "10^-5" (a superscript) beyond.
std::string FormatLogTick(double value);

/// a·t + b·(1 − t), per channel: a colour faded toward b (t in [0, 1]).
Rgb Mix(Rgb a, Rgb b, double t);

/// How a text is sized: tick labels, legends and cells (kBody), axis titles (kLabel), titles.
enum class TextRole { kBody, kLabel, kTitle };

/// A legend entry's sample: a line, a dashed line, a filled or an open marker, a patch.
enum class LegendKind { kLine, kDashed, kMarker, kOpenMarker, kPatch };
struct LegendEntry {
  std::string label;  ///< markup
  Rgb color;
  LegendKind kind = LegendKind::kLine;
  double width_factor = 1.0;  ///< line sample width, in data line widths (a wide band: > 1)
  double opacity = 1.0;       ///< a patch's fill (a translucent interval band: < 1)
};

struct Size {
  double width = 0.0;
  double height = 0.0;
};

/// Size of a text's box in a style, without a figure (for sizing one before it exists).
Size MeasureText(const PlotStyle& style, const std::string& markup, TextRole role);

/// An output file format.
enum class Format { kPng, kSvg, kPdf };
/// The formats named in style.format ("png", "svg", "pdf"), each once, in that order.
std::vector<Format> FormatsOf(const PlotStyle& style);
/// The file extension of a format, with its dot.
const char* Extension(Format format);

class Figure {
 public:
  /// A page of width_pt × height_pt (> 0) drawn into a back end per style.format; the PNG at
  /// style.dpi. @throws base::InvalidField for a bad style.
  Figure(double width_pt, double height_pt, const PlotStyle& style);
  /// A raster-only page at px_per_pt (video frames): its pixels are raster().
  Figure(double width_pt, double height_pt, const PlotStyle& style, double px_per_pt);

  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;
  Figure(Figure&&) = default;  // the back ends move with their owners: raster_ stays valid
  Figure& operator=(Figure&&) = default;

  const PlotStyle& style() const { return style_; }
  double width_pt() const { return width_pt_; }
  double height_pt() const { return height_pt_; }

  // Drawing verbs, in page coordinates (pt, y down).
  /// A polyline; round joins and caps unless `square` (frames, ticks).
  void DrawLine(const std::vector<Pt>& points, Rgb color, double width_pt, bool dashed = false,
                bool square = false);
  void FillPolygon(const std::vector<Pt>& points, Rgb color, double opacity = 1.0);
  void FillRect(const Box& box, Rgb color, double opacity = 1.0);
  void DrawRect(const Box& box, Rgb color, double width_pt);
  void FillCircle(Pt centre, double radius_pt, Rgb color);
  void DrawCircle(Pt centre, double radius_pt, Rgb color, double width_pt);
  /// Clips what follows to box, until the matching PopClip.
  void PushClip(const Box& box);
  void PopClip();

  /// Size of a text's box (the height holds the font's ascent and descent).
  Size TextSize(const std::string& markup, TextRole role) const;
  /// Draws a text whose box is aligned at anchor; the box is moved inside the page if it would
  /// stick out, so no text is ever clipped. vertical: reads bottom to top.
  /// @return the box drawn.
  Box DrawText(const std::string& markup, Pt anchor, HAlign h, VAlign v, TextRole role, Rgb color,
               bool vertical = false);
  /// A figure title centred at the top; returns the y below it.
  double DrawTitle(const std::string& title);
  /// Height of a legend laid out in rows no wider than max_width.
  double LegendHeight(const std::vector<LegendEntry>& entries, double max_width) const;
  /// The entries of each row of that legend: as few rows as fit, the entries shared out evenly
  /// among them when that fits too (no entry alone on a last row).
  std::vector<std::vector<int>> LegendRows(const std::vector<LegendEntry>& entries,
                                           double max_width) const;
  /// Draws a legend in rows no wider than max_width from top_left, each row centred in that width
  /// when `centred`; returns its height.
  double DrawLegend(const std::vector<LegendEntry>& entries, Pt top_left, double max_width,
                    bool centred = false);

  /// Writes one file per format: `path` with its extension replaced by the format's, each
  /// atomically (base::WriteFileAtomic). Call once, after the last drawing call.
  /// @throws std::runtime_error naming the file.
  void Save(const std::string& path);
  /// The raster back end (a figure with PNG among its formats, or a raster-only one).
  RasterSurface& raster();

 private:
  double FontSize(TextRole role) const;
  double LegendSampleWidth() const;
  double LegendEntryWidth(const LegendEntry& entry) const;
  template <class F>
  void Each(F f) {
    for (auto& s : surfaces_) f(*s);
  }

  PlotStyle style_;
  double width_pt_;
  double height_pt_;
  std::vector<Format> formats_;
  std::vector<std::unique_ptr<Surface>> surfaces_;  // one per format, same order
  RasterSurface* raster_ = nullptr;
};

class Panel;
void AlignPlots(const std::vector<Panel*>& panels);

class Panel {
 public:
  /// outer: the panel's rectangle on the page, pt.
  Panel(Figure& figure, const Box& outer);

  void SetTitle(const std::string& title) { title_ = title; }
  void SetXLabel(const std::string& label) { x_label_ = label; }
  void SetYLabel(const std::string& label) { y_label_ = label; }
  /// Fixed limits (no rounding out to ticks).
  void SetXLimits(double lo, double hi);
  void SetYLimits(double lo, double hi);
  /// Grows the data bounds; NaN and infinite values are ignored.
  void Include(const std::vector<double>& x, const std::vector<double>& y);
  void IncludeX(double x);
  void IncludeY(double y);
  void SetLogY(bool log_y) { log_y_ = log_y; }
  /// One data unit is as long on x as on y (the range of one axis grows to fit).
  void SetEqualAspect(bool equal) { equal_aspect_ = equal; }
  void SetShowXTickLabels(bool show) { show_x_tick_labels_ = show; }
  /// Categories at x = 0 … n−1, labelled below the axis (bar charts).
  void SetCategories(const std::vector<std::string>& categories);
  /// A second x axis along the top: the value top[i] sits at x = x[i] (both increasing, the same
  /// length), linearly between; its own nice ticks (the environment steps over the attempts).
  void SetTopAxis(std::vector<double> x, std::vector<double> top, const std::string& label);
  /// Legend entries, laid out in rows above the plot area (outside it, so they never cover data).
  void AddLegend(const LegendEntry& entry) { legend_.push_back(entry); }

  /// Fixes limits, ticks, margins and the mapping; fills the plot area and draws the grid.
  /// @throws PanelTooSmall when the panel is too small for its text (a config's to fix).
  void Layout();
  /// Layout() without drawing: the mapping for a layer drawn over a background that already has
  /// the grid (the video's moving parts).
  void Place();
  /// Lines up the plot areas of panels in one column (a shared x axis): each gets the widest left
  /// and right margins among them. Call after setting their data and text, before Layout().
  friend void AlignPlots(const std::vector<Panel*>& panels);

  // After Layout():
  /// Data → page (pt): x_lo on the plot rectangle's left edge, x_hi on its right edge.
  Pt ToPoint(double x, double y) const;
  const Box& plot_rect() const { return plot_; }
  double x_lo() const { return x_lo_; }
  double x_hi() const { return x_hi_; }
  double y_lo() const { return y_lo_; }
  double y_hi() const { return y_hi_; }
  const Ticks& x_ticks() const { return x_ticks_; }
  const Ticks& y_ticks() const { return y_ticks_; }

  // Data, clipped to the plot area; widths and radii in pt.
  /// A polyline through (x[i], y[i]), broken at NaN.
  void Line(const std::vector<double>& x, const std::vector<double>& y, Rgb color, double width_pt,
            bool dashed = false);
  /// Markers; one on the plot's edge (a rate of 0 or 1) is drawn whole, over the margin.
  void Markers(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
               double radius_pt, bool filled = true);
  /// A shaded span over the whole height from x0 to x1.
  void VSpan(double x0, double x1, Rgb color);
  void HLine(double y, Rgb color, double width_pt, bool dashed = false);
  void VLine(double x, Rgb color, double width_pt, bool dashed = false);
  void FillPolygon(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
                   double opacity = 1.0);
  /// A filled band between lo(x) and hi(x); NaN points break it.
  void Band(const std::vector<double>& x, const std::vector<double>& lo,
            const std::vector<double>& hi, Rgb color, double opacity = 1.0);
  /// A filled rectangle in data coordinates, with an outline when outline_pt > 0.
  void Rect(double x0, double y0, double x1, double y1, Rgb fill, Rgb outline, double outline_pt);
  /// A vertical error bar from lo to hi at x with caps half_cap_pt wide each side.
  void ErrorBar(double x, double lo, double hi, Rgb color, double width_pt, double half_cap_pt);
  /// A text at a data point, kept inside the plot area.
  void Annotate(double x, double y, const std::string& text, HAlign h, VAlign v, Rgb color);

  /// Frame, ticks, tick labels, axis titles, panel title and legend.
  void Finish();

 private:
  void Fit();  // Layout() without drawing
  double YValue(double y) const;
  double TopAxisHeight() const;
  double TopToX(double top) const;
  void DrawTopAxis();
  std::string YTickLabel(double v) const;
  std::string XTickLabel(size_t i) const;

  Figure& fig_;
  Box outer_;
  std::string title_, x_label_, y_label_;
  double data_x_lo_, data_x_hi_, data_y_lo_, data_y_hi_;
  bool fixed_x_ = false, fixed_y_ = false;
  bool log_y_ = false, equal_aspect_ = false, show_x_tick_labels_ = true;
  std::vector<std::string> categories_;
  std::vector<LegendEntry> legend_;
  std::vector<double> top_x_, top_values_;
  std::string top_label_;
  double min_left_ = 0.0, min_right_ = 0.0;  // AlignPlots's margins
  bool laid_out_ = false;
  double x_lo_ = 0.0, x_hi_ = 1.0, y_lo_ = 0.0, y_hi_ = 1.0;
  Ticks x_ticks_, y_ticks_;
  Box plot_;
};

}  // namespace render::detail
