#pragma once
/// Internal to render (and its tests): a small plot canvas on cv::Mat. OpenCV types appear here and
/// nowhere in render's public headers (run_figures.h, video.h, compare_figures.h, run_records.h,
/// csv.h, plot_style.h).
///
/// A Figure is an image drawn `supersample` times larger than its output and shrunk with area
/// averaging when saved. A Panel is one set of axes inside it: give it data bounds (or fixed
/// limits), labels and legend entries, call Layout() (which fixes the ticks, the margins and the
/// data→pixel mapping and draws the grid), draw data, then Finish() (frame, ticks, text, legend).
/// Sizes passed in are style pixels (output pixels at scale 1); positions handed out are drawing
/// pixels.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "render/plot_style.h"

namespace render::detail {

/// Tick positions of one axis.
struct Ticks {
  std::vector<double> values;
  double step = 0.0;  ///< spacing of linear ticks (0 for log ticks)
  int decimals = 0;   ///< digits after the point the labels need
};

/// The smallest 1-2-5 × 10^k step not below raw (raw > 0).
double NiceStep(double raw);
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
/// A tick label: fixed with `decimals` digits, "-0" shown as "0".
std::string FormatTick(double value, int decimals);
/// A log-axis tick label: plain for 1e-3 … 1e4, "1e-5" style beyond.
std::string FormatLogTick(double value);

/// BGR scalar of an sRGB colour.
cv::Scalar ToBgr(Rgb c);
/// a·t + b·(1 − t), per channel: a colour faded toward b (t in [0, 1]).
Rgb Mix(Rgb a, Rgb b, double t);
/// Hershey fonts have ASCII glyphs only: replaces the few non-ASCII symbols gaitlab's labels use
/// (·, ε, τ, φ, °, µ, –, —, ×) by ASCII and drops any other non-ASCII byte.
std::string AsciiText(const std::string& text);

enum class HAlign { kLeft, kCenter, kRight };
enum class VAlign { kTop, kCenter, kBottom };
/// How a text is sized: tick labels and legends (kBody), axis titles (kLabel), titles (kTitle).
enum class TextRole { kBody, kLabel, kTitle };

enum class LegendKind { kLine, kDashed, kMarker, kPatch };
struct LegendEntry {
  std::string label;
  Rgb color;
  LegendKind kind = LegendKind::kLine;
  double width_factor = 1.0;  ///< line sample width, in data line widths (a wide band: > 1)
};

class Figure {
 public:
  /// width, height: output size at scale 1, px (> 0).
  Figure(int width_px, int height_px, const PlotStyle& style);

  const PlotStyle& style() const { return style_; }
  cv::Mat& image() { return image_; }
  const cv::Mat& image() const { return image_; }
  /// Drawing pixels per style pixel: scale × supersample.
  double k() const { return k_; }
  double ToDraw(double style_px) const { return style_px * k_; }
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }

  /// Size of a text's box in drawing pixels (height includes the descender).
  cv::Size TextSize(const std::string& text, TextRole role) const;
  /// Draws a text whose box is aligned at anchor (drawing pixels); the box is moved inside the
  /// image if it would stick out, so no text is ever clipped. vertical: reads bottom to top.
  /// @return the box drawn, drawing pixels.
  cv::Rect DrawText(const std::string& text, cv::Point2d anchor, HAlign h, VAlign v, TextRole role,
                    Rgb color, bool vertical = false);
  /// A figure title centred at the top; returns the y (drawing px) below it.
  double DrawTitle(const std::string& title);
  /// Height (drawing px) of a legend laid out in rows no wider than max_width (drawing px).
  double LegendHeight(const std::vector<LegendEntry>& entries, double max_width) const;
  /// Width (drawing px) of the widest row of that legend.
  double LegendWidth(const std::vector<LegendEntry>& entries, double max_width) const;
  /// Draws a legend in rows no wider than max_width from top_left (drawing px); returns its height.
  double DrawLegend(const std::vector<LegendEntry>& entries, cv::Point2d top_left,
                    double max_width);

  /// The image at output resolution.
  cv::Mat Output() const;
  /// Writes Output() to path atomically (a temporary name with the same extension, then rename).
  /// @throws std::runtime_error naming the file if it cannot be written.
  void Save(const std::string& path) const;

 private:
  std::vector<std::vector<int>> LegendRows(const std::vector<LegendEntry>& entries,
                                           double max_width) const;
  double LegendSampleWidth() const;
  double LegendEntryWidth(const LegendEntry& entry) const;

  PlotStyle style_;
  int width_px_;
  int height_px_;
  double k_;
  cv::Mat image_;
};

/// Encodes `image` by `path`'s extension and writes it atomically (base::WriteFileAtomic).
/// @throws std::runtime_error naming the file.
void WriteImageAtomic(const cv::Mat& image, const std::string& path);

class Panel {
 public:
  /// outer: the panel's rectangle in style pixels (figure coordinates at scale 1).
  Panel(Figure& figure, cv::Rect2d outer_style_px);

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
  /// Legend entries, laid out in rows above the plot area (outside it, so they never cover data).
  void AddLegend(const LegendEntry& entry) { legend_.push_back(entry); }

  /// Fixes limits, ticks, margins and the mapping; fills the plot area and draws the grid.
  void Layout();

  // After Layout():
  /// Data → drawing pixels (continuous; pixel centres are at integer + 0.5 … the mapping puts x_lo
  /// on the plot rectangle's left edge and x_hi on its right edge).
  cv::Point2d ToPixel(double x, double y) const;
  cv::Rect plot_rect() const { return plot_; }
  double x_lo() const { return x_lo_; }
  double x_hi() const { return x_hi_; }
  double y_lo() const { return y_lo_; }
  double y_hi() const { return y_hi_; }
  const Ticks& x_ticks() const { return x_ticks_; }
  const Ticks& y_ticks() const { return y_ticks_; }

  /// A polyline through (x[i], y[i]), broken at NaN; width in style px.
  void Line(const std::vector<double>& x, const std::vector<double>& y, Rgb color, double width_px,
            bool dashed = false);
  void Markers(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
               double radius_px, bool filled = true);
  /// A shaded span over the whole height from x0 to x1.
  void VSpan(double x0, double x1, Rgb color);
  void HLine(double y, Rgb color, double width_px, bool dashed = false);
  void VLine(double x, Rgb color, double width_px, bool dashed = false);
  void FillPolygon(const std::vector<double>& x, const std::vector<double>& y, Rgb color);
  /// A filled band between lo(x) and hi(x); NaN points break it.
  void Band(const std::vector<double>& x, const std::vector<double>& lo,
            const std::vector<double>& hi, Rgb color);
  /// A filled rectangle in data coordinates, with an outline when outline_px > 0.
  void Box(double x0, double y0, double x1, double y1, Rgb fill, Rgb outline, double outline_px);
  /// A vertical error bar from lo to hi at x with caps half_cap_px wide each side.
  void ErrorBar(double x, double lo, double hi, Rgb color, double width_px, double half_cap_px);
  /// A text at a data point, kept inside the plot area.
  void Annotate(double x, double y, const std::string& text, HAlign h, VAlign v, Rgb color);

  /// Frame, ticks, tick labels, axis titles, panel title and legend.
  void Finish();

 private:
  double YValue(double y) const;
  cv::Point Fixed(cv::Point2d p) const;  // drawing px → shifted int point relative to plot_
  void Segments(const std::vector<cv::Point2d>& pts, Rgb color, double width_px, bool dashed);

  Figure& fig_;
  cv::Rect2d outer_;  // drawing px
  std::string title_, x_label_, y_label_;
  double data_x_lo_, data_x_hi_, data_y_lo_, data_y_hi_;
  bool fixed_x_ = false, fixed_y_ = false;
  bool log_y_ = false, equal_aspect_ = false, show_x_tick_labels_ = true;
  std::vector<std::string> categories_;
  std::vector<LegendEntry> legend_;
  bool laid_out_ = false;
  double x_lo_ = 0.0, x_hi_ = 1.0, y_lo_ = 0.0, y_hi_ = 1.0;
  Ticks x_ticks_, y_ticks_;
  cv::Rect plot_;
  cv::Mat roi_;
};

}  // namespace render::detail
