#include "render/canvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "base/demand.h"
#include "base/files.h"
#include "render/figure_common.h"

namespace render::detail {
namespace {

constexpr const char* kMinus = "\u2212";
constexpr double kDashOn = 3.0;          // dash length in line widths
constexpr double kDashOff = 2.0;         // gap length in line widths
constexpr double kLegendSampleEm = 2.2;  // legend sample length in body text heights
constexpr double kLegendGapPads = 2.0;   // space between legend entries, in paddings
constexpr double kPatchInset = 0.15;     // legend patch inset, fraction of the text height
constexpr int kMaxLayoutPasses = 16;
constexpr double kDegenerateSpan = 1.0;      // half-range for constant data at 0
constexpr double kDegenerateRelative = 0.1;  // half-range for constant data, relative to |value|
constexpr double kTickEpsilon = 1e-9;        // relative slack when comparing ticks to limits
constexpr double kMinLabelGapEm = 1.0;       // y tick labels need this many text heights apart
constexpr int kLinearLogDecades = 2;         // fewer decades than this: add 2 and 5 multiples
constexpr double kPlainLogLo = 1e-3;         // log tick labels in plain notation from here …
constexpr double kPlainLogHi = 1e4;          // … to here

}  // namespace

double NiceStep(double raw) {
  GAITLAB_DEMAND(raw > 0 && std::isfinite(raw));
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw * (1 - kTickEpsilon)) return m * magnitude;
  }
  return 10.0 * magnitude;
}

namespace {

int DecimalsFor(double step) {
  if (step <= 0) return 0;
  const int d = static_cast<int>(std::ceil(-std::log10(step) - kTickEpsilon));
  return std::max(0, d);
}

}  // namespace

double StepFor(double span, int target_intervals) {
  // One interval more than asked for, at most: the smallest step not below span / target would
  // give 0–1 in steps of 0.5 for 5 intervals asked, where 0.2 is as near.
  return NiceStep(span / (target_intervals + 1));
}

Ticks NiceTicks(double lo, double hi, int target_intervals) {
  GAITLAB_DEMAND(std::isfinite(lo) && std::isfinite(hi) && lo < hi && target_intervals >= 1);
  Ticks t;
  t.step = StepFor(hi - lo, target_intervals);
  const double first = std::floor(lo / t.step + kTickEpsilon);
  const double last = std::ceil(hi / t.step - kTickEpsilon);
  for (double i = first; i <= last + kTickEpsilon; i += 1.0) t.values.push_back(i * t.step);
  t.decimals = DecimalsFor(t.step);
  return t;
}

Ticks TicksInside(double lo, double hi, double step) {
  GAITLAB_DEMAND(lo < hi && step > 0);
  Ticks t;
  t.step = step;
  const double first = std::ceil(lo / step - kTickEpsilon);
  const double last = std::floor(hi / step + kTickEpsilon);
  for (double i = first; i <= last + kTickEpsilon; i += 1.0) t.values.push_back(i * step);
  t.decimals = DecimalsFor(step);
  return t;
}

AxisLayout LinearAxis(double lo, double hi, int target_intervals, bool fixed) {
  if (fixed) return {TicksInside(lo, hi, StepFor(hi - lo, target_intervals)), lo, hi};
  Ticks ticks = NiceTicks(lo, hi, target_intervals);
  const double first = ticks.values.front();
  const double last = ticks.values.back();
  return {std::move(ticks), first, last};
}

Ticks LogTicks(double lo, double hi) {
  GAITLAB_DEMAND(lo > 0 && lo < hi);
  Ticks t;
  const int first = static_cast<int>(std::floor(std::log10(lo) + kTickEpsilon));
  const int last = static_cast<int>(std::ceil(std::log10(hi) - kTickEpsilon));
  const bool fine = std::log10(hi / lo) < kLinearLogDecades;
  for (int e = first; e <= last; ++e) {
    const double decade = std::pow(10.0, e);
    t.values.push_back(decade);
    if (fine && e < last) {
      t.values.push_back(2 * decade);
      t.values.push_back(5 * decade);
    }
  }
  return t;
}

std::string FormatTick(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  std::string s(buffer);
  // "-0" and "-0.00" read as a sign error.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  if (s[0] == '-') s.replace(0, 1, kMinus);
  return s;
}

std::string FormatLogTick(double value) {
  char buffer[64];
  if (value >= kPlainLogLo * (1 - kTickEpsilon) && value <= kPlainLogHi * (1 + kTickEpsilon)) {
    std::snprintf(buffer, sizeof buffer, "%g", value);
    return buffer;
  }
  // 10 with a superscript exponent; the mantissa, 1 on a decade tick, shown when it is not.
  const int e = static_cast<int>(std::floor(std::log10(value) + kTickEpsilon));
  const double mantissa = value / std::pow(10.0, e);
  std::string s;
  if (std::abs(mantissa - 1) > kTickEpsilon) {
    std::snprintf(buffer, sizeof buffer, "%g\u00D7", mantissa);
    s = buffer;
  }
  return s + "$10^{" + (e < 0 ? std::string(kMinus) : "") + std::to_string(std::abs(e)) + "}$";
}

Rgb Mix(Rgb a, Rgb b, double t) {
  auto ch = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x * t + y * (1 - t), 0.0, 255.0)));
  };
  return {ch(a.r, b.r), ch(a.g, b.g), ch(a.b, b.b)};
}

std::vector<Format> FormatsOf(const PlotStyle& style) {
  std::vector<Format> formats;
  for (Format f : {Format::kPng, Format::kSvg, Format::kPdf}) {
    const std::string name = Extension(f) + 1;
    if (std::find(style.format.begin(), style.format.end(), name) != style.format.end()) {
      formats.push_back(f);
    }
  }
  return formats;
}

const char* Extension(Format format) {
  switch (format) {
    case Format::kPng:
      return ".png";
    case Format::kSvg:
      return ".svg";
    case Format::kPdf:
      return ".pdf";
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// Figure

namespace {

// A length rounded to whole pixels at px_per_pt: every format's page is then the PNG's, pixel for
// pixel (pdftoppm renders a page of 1293.4 px as 1294).
double WholePixels(double length_pt, double px_per_pt) {
  return PixelsFor(length_pt, px_per_pt) / px_per_pt;
}

}  // namespace

Figure::Figure(double width_pt, double height_pt, const PlotStyle& style)
    : style_(style),
      width_pt_(WholePixels(width_pt, style.dpi / kPtPerInch)),
      height_pt_(WholePixels(height_pt, style.dpi / kPtPerInch)) {
  base::Check(style_, "render");
  GAITLAB_DEMAND(style_.palette.size() >= 3 && "one palette colour per motor at least");
  GAITLAB_DEMAND(width_pt > 0 && height_pt > 0);
  width_pt = width_pt_;
  height_pt = height_pt_;
  formats_ = FormatsOf(style_);
  for (Format f : formats_) {
    switch (f) {
      case Format::kPng: {
        auto raster =
            MakeRasterSurface(width_pt, height_pt, style_.dpi / kPtPerInch, style_.background);
        raster_ = raster.get();
        surfaces_.push_back(std::move(raster));
        break;
      }
      case Format::kSvg:
        surfaces_.push_back(MakeSvgSurface(width_pt, height_pt, style_.background));
        break;
      case Format::kPdf:
        surfaces_.push_back(MakePdfSurface(width_pt, height_pt, style_.background));
        break;
    }
  }
}

Figure::Figure(double width_pt, double height_pt, const PlotStyle& style, double px_per_pt)
    : style_(style), width_pt_(width_pt), height_pt_(height_pt), formats_{Format::kPng} {
  base::Check(style_, "render");
  GAITLAB_DEMAND(style_.palette.size() >= 3 && "one palette colour per motor at least");
  GAITLAB_DEMAND(width_pt > 0 && height_pt > 0 && px_per_pt > 0);
  auto raster = MakeRasterSurface(width_pt, height_pt, px_per_pt, style_.background);
  raster_ = raster.get();
  surfaces_.push_back(std::move(raster));
}

void Figure::DrawLine(const std::vector<Pt>& points, Rgb color, double width_pt, bool dashed,
                      bool square) {
  Stroke stroke{color, width_pt, {}, !square};
  if (dashed) stroke.dash_pt = {kDashOn * width_pt, kDashOff * width_pt};
  Paint paint;
  paint.stroke = std::move(stroke);
  Each([&](Surface& s) { s.DrawPath(points, false, paint); });
}

void Figure::FillPolygon(const std::vector<Pt>& points, Rgb color, double opacity) {
  Paint paint;
  paint.fill = color;
  paint.fill_opacity = opacity;
  Each([&](Surface& s) { s.DrawPath(points, true, paint); });
}

void Figure::FillRect(const Box& b, Rgb color, double opacity) {
  FillPolygon({{b.x, b.y}, {b.right(), b.y}, {b.right(), b.bottom()}, {b.x, b.bottom()}}, color,
              opacity);
}

void Figure::DrawRect(const Box& b, Rgb color, double width_pt) {
  const std::vector<Pt> corners{
      {b.x, b.y}, {b.right(), b.y}, {b.right(), b.bottom()}, {b.x, b.bottom()}};
  Paint paint;
  paint.stroke = Stroke{color, width_pt, {}, false};
  Each([&](Surface& s) { s.DrawPath(corners, true, paint); });
}

void Figure::FillCircle(Pt centre, double radius_pt, Rgb color) {
  Paint paint;
  paint.fill = color;
  Each([&](Surface& s) { s.DrawCircle(centre, radius_pt, paint); });
}

void Figure::DrawCircle(Pt centre, double radius_pt, Rgb color, double width_pt) {
  Paint paint;
  paint.stroke = Stroke{color, width_pt, {}, true};
  Each([&](Surface& s) { s.DrawCircle(centre, radius_pt, paint); });
}

void Figure::PushClip(const Box& box) {
  Each([&](Surface& s) { s.PushClip(box); });
}

void Figure::PopClip() {
  Each([](Surface& s) { s.PopClip(); });
}

namespace {

double FontSizeOf(const PlotStyle& style, TextRole role) {
  switch (role) {
    case TextRole::kBody:
      return style.font_size_pt;
    case TextRole::kLabel:
      return style.label_font_size_pt;
    case TextRole::kTitle:
      return style.title_font_size_pt;
  }
  return style.font_size_pt;
}

}  // namespace

Size MeasureText(const PlotStyle& style, const std::string& markup, TextRole role) {
  const TextLine line = LayOutText(markup, FontSizeOf(style, role));
  return {line.width_pt, line.height_pt()};
}

double Figure::FontSize(TextRole role) const {
  return FontSizeOf(style_, role);
}

Size Figure::TextSize(const std::string& markup, TextRole role) const {
  return MeasureText(style_, markup, role);
}

Box Figure::DrawText(const std::string& markup, Pt anchor, HAlign h, VAlign v, TextRole role,
                     Rgb color, bool vertical) {
  const TextLine line = LayOutText(markup, FontSize(role));
  if (line.runs.empty()) return {anchor.x, anchor.y, 0, 0};
  const Size box =
      vertical ? Size{line.height_pt(), line.width_pt} : Size{line.width_pt, line.height_pt()};
  double x = anchor.x, y = anchor.y;
  if (h == HAlign::kCenter) x -= box.width / 2;
  if (h == HAlign::kRight) x -= box.width;
  if (v == VAlign::kCenter) y -= box.height / 2;
  if (v == VAlign::kBottom) y -= box.height;
  x = std::clamp(x, 0.0, std::max(0.0, width_pt_ - box.width));
  y = std::clamp(y, 0.0, std::max(0.0, height_pt_ - box.height));
  const Box drawn{x, y, box.width, box.height};
  // The baseline's start: below the ascent; turned, the ascent lies to the left of the baseline,
  // which starts at the box's bottom.
  const Pt origin = vertical ? Pt{x + line.ascent_pt, y + box.height} : Pt{x, y + line.ascent_pt};
  // The alignment a reader's viewer keeps: along the line, the horizontal one, or for vertical
  // text the vertical one (bottom to top: the line's start is the box's bottom).
  const HAlign along = !vertical              ? h
                       : v == VAlign::kCenter ? HAlign::kCenter
                       : v == VAlign::kTop    ? HAlign::kRight
                                              : HAlign::kLeft;
  Each([&](Surface& s) { s.DrawText(line, origin, along, vertical, color); });
  return drawn;
}

double Figure::DrawTitle(const std::string& title) {
  const double pad = style_.padding_pt;
  const Box r = DrawText(title, {width_pt_ / 2, pad}, HAlign::kCenter, VAlign::kTop,
                         TextRole::kTitle, style_.foreground);
  return r.bottom();
}

double Figure::LegendSampleWidth() const {
  return kLegendSampleEm * TextSize("0", TextRole::kBody).height;
}

double Figure::LegendEntryWidth(const LegendEntry& entry) const {
  return LegendSampleWidth() + style_.padding_pt / 2 + TextSize(entry.label, TextRole::kBody).width;
}

std::vector<std::vector<int>> Figure::LegendRows(const std::vector<LegendEntry>& entries,
                                                 double max_width) const {
  const double gap = kLegendGapPads * style_.padding_pt;
  std::vector<double> widths;
  for (const LegendEntry& e : entries) widths.push_back(LegendEntryWidth(e));
  // Greedy rows first: as few as fit.
  std::vector<std::vector<int>> rows;
  double width = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    if (rows.empty() || width + gap + widths[i] > max_width) {
      rows.emplace_back();
      width = widths[i];
    } else {
      width += gap + widths[i];
    }
    rows.back().push_back(static_cast<int>(i));
  }
  if (rows.size() < 2) return rows;
  // As many rows, their entries shared out evenly, when that fits: no entry left alone on a row.
  const size_t per_row = (entries.size() + rows.size() - 1) / rows.size();
  std::vector<std::vector<int>> even;
  for (size_t i = 0; i < entries.size(); i += per_row) {
    even.emplace_back();
    double w = 0;
    for (size_t j = i; j < std::min(entries.size(), i + per_row); ++j) {
      w += (j > i ? gap : 0) + widths[j];
      even.back().push_back(static_cast<int>(j));
    }
    if (w > max_width) return rows;
  }
  return even.size() == rows.size() ? even : rows;
}

double Figure::LegendHeight(const std::vector<LegendEntry>& entries, double max_width) const {
  const double row_h = TextSize("0", TextRole::kBody).height + style_.padding_pt / 2;
  return LegendRows(entries, max_width).size() * row_h;
}

double Figure::DrawLegend(const std::vector<LegendEntry>& entries, Pt top_left, double max_width,
                          bool centred) {
  const double pad = style_.padding_pt;
  const double body_h = TextSize("0", TextRole::kBody).height;
  const double sample_w = LegendSampleWidth();
  const double gap = kLegendGapPads * pad;
  const double line_w = style_.line_width_pt;
  double y = top_left.y;
  for (const auto& row : LegendRows(entries, max_width)) {
    double row_w = 0;
    for (int idx : row) row_w += (row_w > 0 ? gap : 0) + LegendEntryWidth(entries[idx]);
    double x = top_left.x + (centred ? std::max(0.0, (max_width - row_w) / 2) : 0.0);
    // An entry wider than the room reaches left, over the margin, not into the page's edge.
    if (row_w > max_width) x = std::max(pad, top_left.x + max_width - row_w);
    const double cy = y + body_h / 2;
    for (int idx : row) {
      const LegendEntry& e = entries[idx];
      switch (e.kind) {
        case LegendKind::kLine:
          DrawLine({{x, cy}, {x + sample_w, cy}}, e.color, line_w * e.width_factor, false, true);
          break;
        case LegendKind::kDashed:
          DrawLine({{x, cy}, {x + sample_w, cy}}, e.color, line_w * e.width_factor, true, true);
          break;
        case LegendKind::kMarker:
          FillCircle({x + sample_w / 2, cy}, style_.marker_radius_pt * e.width_factor, e.color);
          break;
        case LegendKind::kOpenMarker:
          DrawCircle({x + sample_w / 2, cy}, style_.marker_radius_pt * e.width_factor, e.color,
                     style_.thin_line_pt);
          break;
        case LegendKind::kPatch: {
          const Box patch{x, y + body_h * kPatchInset, sample_w, body_h * (1 - 2 * kPatchInset)};
          FillRect(patch, e.color, e.opacity);
          DrawRect(patch, style_.foreground, style_.thin_line_pt);
          break;
        }
      }
      const Box r = DrawText(e.label, {x + sample_w + pad / 2, cy}, HAlign::kLeft, VAlign::kCenter,
                             TextRole::kBody, style_.foreground);
      x = r.right() + gap;
    }
    y += body_h + pad / 2;
  }
  return y - top_left.y;
}

void Figure::Save(const std::string& path) {
  EnsureParentFolder(path);
  std::filesystem::path p(path);
  for (size_t i = 0; i < surfaces_.size(); ++i) {
    p.replace_extension(Extension(formats_[i]));
    std::string bytes;
    try {
      bytes = surfaces_[i]->Encode();
    } catch (const std::exception& e) {
      throw std::runtime_error(p.string() + ": " + e.what());
    }
    base::WriteFileAtomic(p, bytes);
  }
}

RasterSurface& Figure::raster() {
  GAITLAB_DEMAND(raster_ != nullptr && "a figure without a PNG back end has no pixels");
  return *raster_;
}

// ---------------------------------------------------------------------------------------------
// Panel

Panel::Panel(Figure& figure, const detail::Box& outer)
    : fig_(figure),
      outer_(outer),
      data_x_lo_(std::numeric_limits<double>::infinity()),
      data_x_hi_(-std::numeric_limits<double>::infinity()),
      data_y_lo_(std::numeric_limits<double>::infinity()),
      data_y_hi_(-std::numeric_limits<double>::infinity()) {}

void Panel::SetXLimits(double lo, double hi) {
  GAITLAB_DEMAND(lo < hi);
  data_x_lo_ = lo;
  data_x_hi_ = hi;
  fixed_x_ = true;
}

void Panel::SetYLimits(double lo, double hi) {
  GAITLAB_DEMAND(lo < hi);
  data_y_lo_ = lo;
  data_y_hi_ = hi;
  fixed_y_ = true;
}

void Panel::IncludeX(double x) {
  if (!std::isfinite(x) || fixed_x_) return;
  data_x_lo_ = std::min(data_x_lo_, x);
  data_x_hi_ = std::max(data_x_hi_, x);
}

void Panel::IncludeY(double y) {
  if (!std::isfinite(y) || fixed_y_) return;
  if (log_y_ && y <= 0) return;
  data_y_lo_ = std::min(data_y_lo_, y);
  data_y_hi_ = std::max(data_y_hi_, y);
}

void Panel::Include(const std::vector<double>& x, const std::vector<double>& y) {
  for (double v : x) IncludeX(v);
  for (double v : y) IncludeY(v);
}

void Panel::SetTopAxis(std::vector<double> x, std::vector<double> top, const std::string& label) {
  GAITLAB_DEMAND(x.size() == top.size());
  top_x_ = std::move(x);
  top_values_ = std::move(top);
  top_label_ = label;
}

double Panel::TopAxisHeight() const {
  if (top_x_.size() < 2) return 0;
  const PlotStyle& st = fig_.style();
  return st.tick_length_pt + st.padding_pt / 2 + fig_.TextSize("0", TextRole::kBody).height +
         (top_label_.empty() ? 0
                             : st.padding_pt / 2 + fig_.TextSize("Ag", TextRole::kLabel).height);
}

double Panel::TopToX(double top) const {
  const auto it = std::lower_bound(top_values_.begin(), top_values_.end(), top);
  if (it == top_values_.begin()) return top_x_.front();
  if (it == top_values_.end()) return top_x_.back();
  const size_t i = it - top_values_.begin();
  const double t0 = top_values_[i - 1], t1 = top_values_[i];
  const double f = t1 > t0 ? (top - t0) / (t1 - t0) : 0.0;
  return top_x_[i - 1] + f * (top_x_[i] - top_x_[i - 1]);
}

void Panel::DrawTopAxis() {
  if (top_x_.size() < 2 || !(top_values_.front() < top_values_.back())) return;
  const PlotStyle& st = fig_.style();
  const double pad = st.padding_pt, tick = st.tick_length_pt;
  // The most ticks whose labels do not touch: the mapping need not be linear.
  for (int target = st.target_ticks; target >= 1; --target) {
    const Ticks t = TicksInside(top_values_.front(), top_values_.back(),
                                StepFor(top_values_.back() - top_values_.front(), target));
    std::vector<std::pair<double, std::string>> placed;
    bool apart = true;
    double last_right = -1e300;
    for (double v : t.values) {
      const double x = TopToX(v);
      if (x < x_lo_ || x > x_hi_) continue;
      const double px = ToPoint(x, y_hi_).x;
      const std::string label = FormatTick(v, t.decimals);
      const double w = fig_.TextSize(label, TextRole::kBody).width;
      apart = apart && px - w / 2 > last_right + pad;
      last_right = px + w / 2;
      placed.emplace_back(px, label);
    }
    if (!apart && target > 1) continue;
    for (const auto& [px, label] : placed) {
      fig_.DrawLine({{px, plot_.y - tick}, {px, plot_.y}}, st.foreground, st.thin_line_pt, false,
                    true);
      fig_.DrawText(label, {px, plot_.y - tick - pad / 2}, HAlign::kCenter, VAlign::kBottom,
                    TextRole::kBody, st.foreground);
    }
    break;
  }
  if (!top_label_.empty()) {
    const double y =
        plot_.y - tick - pad / 2 - fig_.TextSize("0", TextRole::kBody).height - pad / 2;
    fig_.DrawText(top_label_, {plot_.x + plot_.width / 2, y}, HAlign::kCenter, VAlign::kBottom,
                  TextRole::kLabel, st.foreground);
  }
}

void Panel::SetCategories(const std::vector<std::string>& categories) {
  categories_ = categories;
  SetXLimits(-0.5, std::max<double>(1, categories.size()) - 0.5);
}

namespace {

// Limits for autoscaled data: empty → a unit range, constant → a small range around the value.
std::pair<double, double> RawRange(double lo, double hi, bool log) {
  if (!(lo <= hi)) return log ? std::pair{1.0, 10.0} : std::pair{0.0, 1.0};
  if (lo < hi) return {lo, hi};
  if (log) return {lo / 2, lo * 2};
  const double half = lo == 0 ? kDegenerateSpan : std::abs(lo) * kDegenerateRelative;
  return {lo - half, hi + half};
}

}  // namespace

std::string Panel::YTickLabel(double v) const {
  return log_y_ ? FormatLogTick(v) : FormatTick(v, y_ticks_.decimals);
}

std::string Panel::XTickLabel(size_t i) const {
  return !categories_.empty() ? categories_[i] : FormatTick(x_ticks_.values[i], x_ticks_.decimals);
}

void Panel::Layout() {
  Fit();
  const PlotStyle& st = fig_.style();
  // Background and grid.
  fig_.FillRect(plot_, st.background);
  if (categories_.empty()) {  // bars need no vertical grid
    for (double v : x_ticks_.values) {
      const double px = ToPoint(v, y_lo_).x;
      fig_.DrawLine({{px, plot_.y}, {px, plot_.bottom()}}, st.grid, st.thin_line_pt, false, true);
    }
  }
  for (double v : y_ticks_.values) {
    const double py = ToPoint(x_lo_, v).y;
    fig_.DrawLine({{plot_.x, py}, {plot_.right(), py}}, st.grid, st.thin_line_pt, false, true);
  }
  laid_out_ = true;
}

void Panel::Place() {
  Fit();
  laid_out_ = true;
}

void AlignPlots(const std::vector<Panel*>& panels) {
  double left = 0, right = 0;
  for (Panel* p : panels) {
    p->Fit();
    left = std::max(left, p->plot_.x - p->outer_.x);
    right = std::max(right, p->outer_.right() - p->plot_.right());
  }
  for (Panel* p : panels) {
    p->min_left_ = left;
    p->min_right_ = right;
  }
}

void Panel::Fit() {
  const PlotStyle& st = fig_.style();
  const double pad = st.padding_pt;
  const double tick = st.tick_length_pt;
  const double body_h = fig_.TextSize("0", TextRole::kBody).height;
  const double label_h = fig_.TextSize("Ag", TextRole::kLabel).height;
  const double title_h = fig_.TextSize("Ag", TextRole::kTitle).height;

  const auto [rx_lo, rx_hi] = RawRange(data_x_lo_, data_x_hi_, false);
  const auto [ry_lo, ry_hi] = RawRange(data_y_lo_, data_y_hi_, log_y_);
  int target_x = st.target_ticks, target_y = st.target_ticks;
  double left = min_left_, right = std::max(pad, min_right_), bottom = 0;

  for (int pass = 0; pass < kMaxLayoutPasses; ++pass) {
    // Ticks and limits from the data alone.
    if (!categories_.empty()) {
      x_ticks_ = Ticks{};
      for (size_t i = 0; i < categories_.size(); ++i) x_ticks_.values.push_back(double(i));
      x_ticks_.step = 1;
      x_lo_ = rx_lo;
      x_hi_ = rx_hi;
    } else {
      AxisLayout x = LinearAxis(rx_lo, rx_hi, target_x, fixed_x_);
      x_ticks_ = std::move(x.ticks);
      x_lo_ = x.lo;
      x_hi_ = x.hi;
    }
    if (log_y_) {
      y_ticks_ = LogTicks(ry_lo, ry_hi);
      y_lo_ = fixed_y_ ? ry_lo : y_ticks_.values.front();
      y_hi_ = fixed_y_ ? ry_hi : y_ticks_.values.back();
      std::erase_if(y_ticks_.values, [&](double v) {
        return v < y_lo_ * (1 - kTickEpsilon) || v > y_hi_ * (1 + kTickEpsilon);
      });
    } else {
      AxisLayout y = LinearAxis(ry_lo, ry_hi, target_y, fixed_y_);
      y_ticks_ = std::move(y.ticks);
      y_lo_ = y.lo;
      y_hi_ = y.hi;
    }

    // Margins from the text they hold; they only ever grow, so the passes settle.
    double y_label_w = 0;
    for (double v : y_ticks_.values) {
      y_label_w = std::max(y_label_w, fig_.TextSize(YTickLabel(v), TextRole::kBody).width);
    }
    left =
        std::max(left, pad + (y_label_.empty() ? 0 : label_h + pad) + y_label_w + pad / 2 + tick);
    bottom = std::max(bottom, tick + pad / 2 + (show_x_tick_labels_ ? body_h : 0) +
                                  (x_label_.empty() ? 0 : pad / 2 + label_h) + pad);
    if (show_x_tick_labels_ && !x_ticks_.values.empty()) {
      right = std::max(
          right,
          pad + fig_.TextSize(XTickLabel(x_ticks_.values.size() - 1), TextRole::kBody).width / 2.0);
    }
    const double plot_w = outer_.width - left - right;
    double top = pad + (title_.empty() ? 0 : title_h + pad / 2);
    if (!legend_.empty()) top += fig_.LegendHeight(legend_, plot_w) + pad / 2;
    top += TopAxisHeight();
    const double plot_h = outer_.height - top - bottom;
    if (plot_w < 1 || plot_h < 1) {
      // Reachable from the config (a narrow figure, a large font): the user's to fix, not a bug.
      throw PanelTooSmall(
          "render: a panel of " + std::to_string(int(outer_.width / kPtPerMm)) + " x " +
          std::to_string(int(outer_.height / kPtPerMm)) +
          " mm is too small for its text; raise render.width_mm / render.panel_height_mm or "
          "lower render.font_size_pt");
    }
    plot_ = {outer_.x + left, outer_.y + top, plot_w, plot_h};

    if (equal_aspect_ && !log_y_) {
      const double sx = plot_.width / (x_hi_ - x_lo_);
      const double sy = plot_.height / (y_hi_ - y_lo_);
      if (sx > sy) {
        const double c = (x_lo_ + x_hi_) / 2, half = plot_.width / sy / 2;
        x_lo_ = c - half;
        x_hi_ = c + half;
        x_ticks_ = TicksInside(x_lo_, x_hi_, x_ticks_.step);
      } else {
        const double c = (y_lo_ + y_hi_) / 2, half = plot_.height / sx / 2;
        y_lo_ = c - half;
        y_hi_ = c + half;
        y_ticks_ = TicksInside(y_lo_, y_hi_, y_ticks_.step);
      }
    }

    // Crowded tick labels: fewer ticks, another pass.
    bool crowded = false;
    if (show_x_tick_labels_ && categories_.empty() && target_x > 1) {
      double total = 0;
      for (size_t i = 0; i < x_ticks_.values.size(); ++i) {
        total += fig_.TextSize(XTickLabel(i), TextRole::kBody).width + pad;
      }
      if (total > plot_.width) {
        --target_x;
        crowded = true;
      }
    }
    // Labels closer than they are tall: a coarser step, unless it leaves fewer than two ticks.
    if (!log_y_ && target_y > 1 &&
        y_ticks_.step / (y_hi_ - y_lo_) * plot_.height < body_h * (1 + kMinLabelGapEm) &&
        LinearAxis(ry_lo, ry_hi, target_y - 1, fixed_y_).ticks.values.size() >= 2) {
      --target_y;
      crowded = true;
    }
    double y_label_w_now = 0;
    for (double v : y_ticks_.values) {
      y_label_w_now = std::max(y_label_w_now, fig_.TextSize(YTickLabel(v), TextRole::kBody).width);
    }
    const bool margins_hold = y_label_w_now <= y_label_w;
    if (!crowded && margins_hold && pass > 0) break;
  }
}

double Panel::YValue(double y) const {
  return log_y_ ? std::log10(y) : y;
}

Pt Panel::ToPoint(double x, double y) const {
  const double ylo = YValue(y_lo_), yhi = YValue(y_hi_);
  return {plot_.x + (x - x_lo_) / (x_hi_ - x_lo_) * plot_.width,
          plot_.y + (yhi - YValue(y)) / (yhi - ylo) * plot_.height};
}

void Panel::Line(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
                 double width_pt, bool dashed) {
  GAITLAB_DEMAND(laid_out_ && x.size() == y.size());
  fig_.PushClip(plot_);
  std::vector<Pt> run;
  for (size_t i = 0; i <= x.size(); ++i) {
    const bool ok =
        i < x.size() && std::isfinite(x[i]) && std::isfinite(y[i]) && (!log_y_ || y[i] > 0);
    if (ok) {
      run.push_back(ToPoint(x[i], y[i]));
    } else if (run.size() == 1) {
      fig_.FillCircle(run[0], width_pt / 2, color);  // a lone point still shows
      run.clear();
    } else if (!run.empty()) {
      fig_.DrawLine(run, color, width_pt, dashed);
      run.clear();
    }
  }
  fig_.PopClip();
}

void Panel::Markers(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
                    double radius_pt, bool filled) {
  GAITLAB_DEMAND(laid_out_ && x.size() == y.size());
  const double w = fig_.style().thin_line_pt;
  // A marker on the plot's edge (a rate of 0 or 1, the last attempt) is drawn whole, over the
  // margin, rather than cut in half; markers outside the limits are not drawn.
  const double reach = radius_pt + w;
  fig_.PushClip(
      {plot_.x - reach, plot_.y - reach, plot_.width + 2 * reach, plot_.height + 2 * reach});
  const double eps = kTickEpsilon * (x_hi_ - x_lo_);
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || (log_y_ && y[i] <= 0)) continue;
    const bool inside_y =
        log_y_ ? (y[i] >= y_lo_ * (1 - kTickEpsilon) && y[i] <= y_hi_ * (1 + kTickEpsilon))
               : (y[i] >= std::min(y_lo_, y_hi_) - kTickEpsilon * std::abs(y_hi_ - y_lo_) &&
                  y[i] <= std::max(y_lo_, y_hi_) + kTickEpsilon * std::abs(y_hi_ - y_lo_));
    if (x[i] < x_lo_ - eps || x[i] > x_hi_ + eps || !inside_y) continue;
    if (filled) {
      fig_.FillCircle(ToPoint(x[i], y[i]), radius_pt, color);
    } else {
      fig_.DrawCircle(ToPoint(x[i], y[i]), radius_pt, color, w);
    }
  }
  fig_.PopClip();
}

void Panel::VSpan(double x0, double x1, Rgb color) {
  GAITLAB_DEMAND(laid_out_);
  const double a = std::clamp(ToPoint(x0, y_lo_).x, plot_.x, plot_.right());
  const double b = std::clamp(ToPoint(x1, y_lo_).x, plot_.x, plot_.right());
  if (std::abs(b - a) <= 0) return;
  fig_.FillRect({std::min(a, b), plot_.y, std::abs(b - a), plot_.height}, color);
}

void Panel::HLine(double y, Rgb color, double width_pt, bool dashed) {
  Line({x_lo_, x_hi_}, {y, y}, color, width_pt, dashed);
}

void Panel::VLine(double x, Rgb color, double width_pt, bool dashed) {
  Line({x, x}, {y_lo_, y_hi_}, color, width_pt, dashed);
}

void Panel::FillPolygon(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
                        double opacity) {
  GAITLAB_DEMAND(laid_out_ && x.size() == y.size());
  std::vector<Pt> pts;
  for (size_t i = 0; i < x.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) pts.push_back(ToPoint(x[i], y[i]));
  }
  if (pts.size() < 3) return;
  fig_.PushClip(plot_);
  fig_.FillPolygon(pts, color, opacity);
  fig_.PopClip();
}

void Panel::Band(const std::vector<double>& x, const std::vector<double>& lo,
                 const std::vector<double>& hi, Rgb color, double opacity) {
  GAITLAB_DEMAND(x.size() == lo.size() && x.size() == hi.size());
  std::vector<double> px, py;
  auto flush = [&](size_t begin, size_t end) {
    if (end - begin < 2) return;
    px.clear();
    py.clear();
    for (size_t i = begin; i < end; ++i) {
      px.push_back(x[i]);
      py.push_back(hi[i]);
    }
    for (size_t i = end; i-- > begin;) {
      px.push_back(x[i]);
      py.push_back(lo[i]);
    }
    FillPolygon(px, py, color, opacity);
  };
  size_t begin = 0;
  for (size_t i = 0; i <= x.size(); ++i) {
    const bool ok =
        i < x.size() && std::isfinite(x[i]) && std::isfinite(lo[i]) && std::isfinite(hi[i]);
    if (!ok) {
      flush(begin, i);
      begin = i + 1;
    }
  }
}

void Panel::Rect(double x0, double y0, double x1, double y1, Rgb fill, Rgb outline,
                 double outline_pt) {
  FillPolygon({x0, x1, x1, x0}, {y0, y0, y1, y1}, fill);
  if (outline_pt > 0) Line({x0, x1, x1, x0, x0}, {y0, y0, y1, y1, y0}, outline, outline_pt);
}

void Panel::ErrorBar(double x, double lo, double hi, Rgb color, double width_pt,
                     double half_cap_pt) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return;
  const double cap = half_cap_pt / plot_.width * (x_hi_ - x_lo_);
  Line({x, x}, {lo, hi}, color, width_pt);
  Line({x - cap, x + cap}, {lo, lo}, color, width_pt);
  Line({x - cap, x + cap}, {hi, hi}, color, width_pt);
}

void Panel::Annotate(double x, double y, const std::string& text, HAlign h, VAlign v, Rgb color) {
  const Size s = fig_.TextSize(text, TextRole::kBody);
  Pt p = ToPoint(x, y);
  if (h == HAlign::kCenter) p.x -= s.width / 2;
  if (h == HAlign::kRight) p.x -= s.width;
  if (v == VAlign::kCenter) p.y -= s.height / 2;
  if (v == VAlign::kBottom) p.y -= s.height;
  p.x = std::clamp(p.x, plot_.x, std::max(plot_.x, plot_.right() - s.width));
  p.y = std::clamp(p.y, plot_.y, std::max(plot_.y, plot_.bottom() - s.height));
  fig_.DrawText(text, p, HAlign::kLeft, VAlign::kTop, TextRole::kBody, color);
}

void Panel::Finish() {
  GAITLAB_DEMAND(laid_out_);
  const PlotStyle& st = fig_.style();
  const double pad = st.padding_pt;
  const double tick = st.tick_length_pt;
  const double thin = st.thin_line_pt;

  // Frame and ticks, outward so they never hide data.
  fig_.DrawRect(plot_, st.foreground, thin);
  const double bottom = plot_.bottom();
  double x_label_bottom = bottom + tick;
  for (size_t i = 0; i < x_ticks_.values.size(); ++i) {
    const double px = ToPoint(x_ticks_.values[i], y_lo_).x;
    fig_.DrawLine({{px, bottom}, {px, bottom + tick}}, st.foreground, thin, false, true);
    if (!show_x_tick_labels_) continue;
    const detail::Box r =
        fig_.DrawText(XTickLabel(i), {px, bottom + tick + pad / 2}, HAlign::kCenter, VAlign::kTop,
                      TextRole::kBody, st.foreground);
    x_label_bottom = std::max(x_label_bottom, r.bottom());
  }
  double y_label_left = plot_.x - tick;
  for (double v : y_ticks_.values) {
    const double py = ToPoint(x_lo_, v).y;
    fig_.DrawLine({{plot_.x - tick, py}, {plot_.x, py}}, st.foreground, thin, false, true);
    const detail::Box r =
        fig_.DrawText(YTickLabel(v), {plot_.x - tick - pad / 2, py}, HAlign::kRight,
                      VAlign::kCenter, TextRole::kBody, st.foreground);
    y_label_left = std::min(y_label_left, r.x);
  }

  // Axis titles.
  if (!x_label_.empty()) {
    fig_.DrawText(x_label_, {plot_.x + plot_.width / 2, x_label_bottom + pad / 2}, HAlign::kCenter,
                  VAlign::kTop, TextRole::kLabel, st.foreground);
  }
  if (!y_label_.empty()) {
    fig_.DrawText(y_label_, {y_label_left - pad, plot_.y + plot_.height / 2}, HAlign::kRight,
                  VAlign::kCenter, TextRole::kLabel, st.foreground, /*vertical=*/true);
  }

  DrawTopAxis();

  // Title and legend above the plot (and above the top axis).
  double y = outer_.y + pad;
  if (!title_.empty()) {
    // A title wider than its panel steps down a text size, then stays inside the panel: it must
    // not run into the next panel's title.
    TextRole role = TextRole::kTitle;
    const double room = outer_.width - 2 * pad;
    if (fig_.TextSize(title_, role).width > room) role = TextRole::kLabel;
    if (fig_.TextSize(title_, role).width > room) role = TextRole::kBody;
    const double w = fig_.TextSize(title_, role).width;
    const double cx = std::clamp(plot_.x + plot_.width / 2, outer_.x + pad + w / 2,
                                 std::max(outer_.x + pad + w / 2, outer_.right() - pad - w / 2));
    const detail::Box r =
        fig_.DrawText(title_, {cx, y}, HAlign::kCenter, VAlign::kTop, role, st.foreground);
    y = std::max(r.bottom(), y + fig_.TextSize("Ag", TextRole::kTitle).height) + pad / 2;
  }
  if (!legend_.empty()) fig_.DrawLegend(legend_, {plot_.x, y}, plot_.width);
}

}  // namespace render::detail
