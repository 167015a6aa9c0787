#include "render/canvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/demand.h"
#include "base/files.h"

namespace render::detail {
namespace {

constexpr int kShift = 4;  // sub-pixel bits for OpenCV drawing: coordinates × 16
constexpr double kShiftScale = 1 << kShift;
constexpr double kMaxCoord = 1e7;  // keeps shifted coordinates far inside int range
constexpr int kBodyFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kTitleFont = cv::FONT_HERSHEY_DUPLEX;
// Hershey stroke width per unit of font scale, in drawing pixels per k: 0.5 → one output pixel.
constexpr double kStrokePerFontScale = 2.0;
constexpr double kDashOn = 4.0;          // dash length in line widths
constexpr double kDashOff = 3.0;         // gap length in line widths
constexpr double kLegendSampleEm = 2.2;  // legend sample length in body text heights
constexpr double kLegendGapPads = 2.0;   // space between legend entries, in paddings
constexpr double kPatchInset = 0.1;      // legend patch inset, fraction of the text height
constexpr int kMaxLayoutPasses = 16;
constexpr double kDegenerateSpan = 1.0;      // half-range for constant data at 0
constexpr double kDegenerateRelative = 0.1;  // half-range for constant data, relative to |value|
constexpr double kTickEpsilon = 1e-9;        // relative slack when comparing ticks to limits
constexpr double kMinLabelGapEm = 1.0;       // y tick labels need this many text heights apart
constexpr int kLinearLogDecades = 2;         // fewer decades than this: add 2 and 5 multiples
constexpr double kPlainLogLo = 1e-3;         // log tick labels in plain notation from here …
constexpr double kPlainLogHi = 1e4;          // … to here

int Thickness(double px) {
  return std::max(1, static_cast<int>(std::lround(px)));
}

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

Ticks NiceTicks(double lo, double hi, int target_intervals) {
  GAITLAB_DEMAND(std::isfinite(lo) && std::isfinite(hi) && lo < hi && target_intervals >= 1);
  Ticks t;
  t.step = NiceStep((hi - lo) / target_intervals);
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
  if (fixed) return {TicksInside(lo, hi, NiceStep((hi - lo) / target_intervals)), lo, hi};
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
  return s;
}

std::string FormatLogTick(double value) {
  char buffer[64];
  if (value >= kPlainLogLo * (1 - kTickEpsilon) && value <= kPlainLogHi * (1 + kTickEpsilon)) {
    std::snprintf(buffer, sizeof buffer, "%g", value);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.0e", value);
    // "1e-05" → "1e-5"
    std::string s(buffer);
    const auto e = s.find('e');
    std::string mant = s.substr(0, e), exp = s.substr(e + 1);
    const bool neg = exp[0] == '-';
    exp = exp.substr(exp[0] == '-' || exp[0] == '+' ? 1 : 0);
    exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
    return mant + "e" + (neg ? "-" : "") + exp;
  }
  return buffer;
}

cv::Scalar ToBgr(Rgb c) {
  return cv::Scalar(c.b, c.g, c.r);
}

Rgb Mix(Rgb a, Rgb b, double t) {
  auto ch = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x * t + y * (1 - t), 0.0, 255.0)));
  };
  return {ch(a.r, b.r), ch(a.g, b.g), ch(a.b, b.b)};
}

std::string AsciiText(const std::string& text) {
  static const std::pair<const char*, const char*> kReplacements[] = {
      {"\u00B7", " "},    {"\u03B5", "eps"}, {"\u03C4", "tau"}, {"\u03C6", "phi"},
      {"\u00B0", " deg"}, {"\u00B5", "u"},   {"\u03BC", "u"},   {"\u2013", "-"},
      {"\u2014", "-"},    {"\u00D7", "x"},   {"\u2212", "-"},   {"\u00B1", "+/-"}};
  std::string out;
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      out += text[i++];
      continue;
    }
    bool replaced = false;
    for (const auto& [from, to] : kReplacements) {
      const size_t n = std::char_traits<char>::length(from);
      if (text.compare(i, n, from) == 0) {
        out += to;
        i += n;
        replaced = true;
        break;
      }
    }
    if (!replaced) ++i;  // drop an unknown byte: a '?' glyph would look like a bug
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Figure

Figure::Figure(int width_px, int height_px, const PlotStyle& style)
    : style_(style), width_px_(width_px), height_px_(height_px) {
  base::Check(style_, "render");
  GAITLAB_DEMAND(style_.palette.size() >= 3 && "one palette colour per motor at least");
  GAITLAB_DEMAND(width_px > 0 && height_px > 0);
  k_ = style_.scale * style_.supersample;
  const int w = static_cast<int>(std::lround(width_px * style_.scale)) * style_.supersample;
  const int h = static_cast<int>(std::lround(height_px * style_.scale)) * style_.supersample;
  image_ = cv::Mat(h, w, CV_8UC3, ToBgr(style_.background));
}

namespace {

struct FontSpec {
  int face;
  double scale;
  int thickness;
};

FontSpec Font(const PlotStyle& s, double k, TextRole role) {
  double factor = 1.0;
  int face = kBodyFont;
  if (role == TextRole::kLabel) factor = s.label_font_factor;
  if (role == TextRole::kTitle) {
    factor = s.title_font_factor;
    face = kTitleFont;
  }
  const double scale = s.font_scale * factor;
  return {face, scale * k, Thickness(scale * kStrokePerFontScale * k)};
}

}  // namespace

cv::Size Figure::TextSize(const std::string& text, TextRole role) const {
  const FontSpec f = Font(style_, k_, role);
  int baseline = 0;
  const cv::Size s = cv::getTextSize(AsciiText(text), f.face, f.scale, f.thickness, &baseline);
  return {s.width + f.thickness, s.height + baseline + f.thickness};
}

cv::Rect Figure::DrawText(const std::string& raw, cv::Point2d anchor, HAlign h, VAlign v,
                          TextRole role, Rgb color, bool vertical) {
  const std::string text = AsciiText(raw);
  if (text.empty()) return {};
  const FontSpec f = Font(style_, k_, role);
  int baseline = 0;
  const cv::Size glyphs = cv::getTextSize(text, f.face, f.scale, f.thickness, &baseline);
  const cv::Size box_h(glyphs.width + f.thickness, glyphs.height + baseline + f.thickness);
  const cv::Size box = vertical ? cv::Size(box_h.height, box_h.width) : box_h;
  double x = anchor.x, y = anchor.y;
  if (h == HAlign::kCenter) x -= box.width / 2.0;
  if (h == HAlign::kRight) x -= box.width;
  if (v == VAlign::kCenter) y -= box.height / 2.0;
  if (v == VAlign::kBottom) y -= box.height;
  int x0 = static_cast<int>(std::lround(x)), y0 = static_cast<int>(std::lround(y));
  x0 = std::clamp(x0, 0, std::max(0, image_.cols - box.width));
  y0 = std::clamp(y0, 0, std::max(0, image_.rows - box.height));
  const cv::Rect rect(x0, y0, std::min(box.width, image_.cols), std::min(box.height, image_.rows));
  const cv::Point origin(f.thickness / 2, glyphs.height + f.thickness / 2);
  if (!vertical) {
    cv::putText(image_, text, origin + rect.tl(), f.face, f.scale, ToBgr(color), f.thickness,
                cv::LINE_AA);
    return rect;
  }
  // OpenCV cannot draw rotated text: draw it as coverage into a mask, rotate, blend.
  cv::Mat mask(box_h, CV_8UC1, cv::Scalar(0));
  cv::putText(mask, text, origin, f.face, f.scale, cv::Scalar(255), f.thickness, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(mask, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Mat target = image_(rect);
  const cv::Vec3b c(color.b, color.g, color.r);
  for (int r = 0; r < rect.height; ++r) {
    for (int col = 0; col < rect.width; ++col) {
      const double a = rotated.at<std::uint8_t>(r, col) / 255.0;
      if (a <= 0) continue;
      cv::Vec3b& p = target.at<cv::Vec3b>(r, col);
      for (int ch = 0; ch < 3; ++ch)
        p[ch] = cv::saturate_cast<std::uint8_t>(p[ch] * (1 - a) + c[ch] * a);
    }
  }
  return rect;
}

double Figure::DrawTitle(const std::string& title) {
  const double pad = ToDraw(style_.padding_px);
  const cv::Rect r = DrawText(title, {image_.cols / 2.0, pad}, HAlign::kCenter, VAlign::kTop,
                              TextRole::kTitle, style_.foreground);
  return r.y + r.height;
}

double Figure::LegendSampleWidth() const {
  return kLegendSampleEm * TextSize("0", TextRole::kBody).height;
}

double Figure::LegendEntryWidth(const LegendEntry& entry) const {
  return LegendSampleWidth() + ToDraw(style_.padding_px) / 2 +
         TextSize(entry.label, TextRole::kBody).width;
}

double Figure::LegendWidth(const std::vector<LegendEntry>& entries, double max_width) const {
  const double gap = kLegendGapPads * ToDraw(style_.padding_px);
  double widest = 0;
  for (const auto& row : LegendRows(entries, max_width)) {
    double w = 0;
    for (int i : row) w += (w > 0 ? gap : 0) + LegendEntryWidth(entries[i]);
    widest = std::max(widest, w);
  }
  return widest;
}

std::vector<std::vector<int>> Figure::LegendRows(const std::vector<LegendEntry>& entries,
                                                 double max_width) const {
  const double pad = ToDraw(style_.padding_px);
  const double gap = kLegendGapPads * pad;
  std::vector<std::vector<int>> rows;
  double width = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    const double w = LegendEntryWidth(entries[i]);
    if (rows.empty() || width + gap + w > max_width) {
      rows.emplace_back();
      width = w;
    } else {
      width += gap + w;
    }
    rows.back().push_back(static_cast<int>(i));
  }
  return rows;
}

double Figure::LegendHeight(const std::vector<LegendEntry>& entries, double max_width) const {
  const double row_h = TextSize("0", TextRole::kBody).height + ToDraw(style_.padding_px) / 2;
  return LegendRows(entries, max_width).size() * row_h;
}

double Figure::DrawLegend(const std::vector<LegendEntry>& entries, cv::Point2d top_left,
                          double max_width) {
  const double pad = ToDraw(style_.padding_px);
  const double body_h = TextSize("0", TextRole::kBody).height;
  const double sample_w = LegendSampleWidth();
  const double gap = kLegendGapPads * pad;
  const int line_w = Thickness(ToDraw(style_.line_width_px));
  const int thin = Thickness(ToDraw(style_.thin_line_px));
  const auto fx = [](double v) { return static_cast<int>(std::lround(v * kShiftScale)); };
  double y = top_left.y;
  for (const auto& row : LegendRows(entries, max_width)) {
    double x = top_left.x;
    const double cy = y + body_h / 2;
    for (int idx : row) {
      const LegendEntry& e = entries[idx];
      const cv::Scalar c = ToBgr(e.color);
      switch (e.kind) {
        case LegendKind::kLine:
          cv::line(image_, {fx(x), fx(cy)}, {fx(x + sample_w), fx(cy)}, c,
                   Thickness(line_w * e.width_factor), cv::LINE_AA, kShift);
          break;
        case LegendKind::kDashed: {
          const double on = kDashOn * line_w, off = kDashOff * line_w;
          for (double s = 0; s < sample_w; s += on + off) {
            cv::line(image_, {fx(x + s), fx(cy)}, {fx(x + std::min(s + on, sample_w)), fx(cy)}, c,
                     line_w, cv::LINE_AA, kShift);
          }
          break;
        }
        case LegendKind::kMarker:
          cv::circle(image_, {fx(x + sample_w / 2), fx(cy)}, fx(ToDraw(style_.marker_radius_px)), c,
                     cv::FILLED, cv::LINE_AA, kShift);
          break;
        case LegendKind::kPatch: {
          const cv::Rect patch(static_cast<int>(x), static_cast<int>(y + body_h * kPatchInset),
                               static_cast<int>(sample_w),
                               static_cast<int>(body_h * (1 - 2 * kPatchInset)));
          cv::rectangle(image_, patch, c, cv::FILLED);
          cv::rectangle(image_, patch, ToBgr(style_.foreground), thin);
          break;
        }
      }
      const cv::Rect r = DrawText(e.label, {x + sample_w + pad / 2, cy}, HAlign::kLeft,
                                  VAlign::kCenter, TextRole::kBody, style_.foreground);
      x = r.x + r.width + gap;
    }
    y += body_h + pad / 2;
  }
  return y - top_left.y;
}

cv::Mat Figure::Output() const {
  if (style_.supersample == 1) return image_.clone();
  cv::Mat out;
  cv::resize(image_, out,
             cv::Size(image_.cols / style_.supersample, image_.rows / style_.supersample), 0, 0,
             cv::INTER_AREA);
  return out;
}

void Figure::Save(const std::string& path) const {
  WriteImageAtomic(Output(), path);
}

void WriteImageAtomic(const cv::Mat& image, const std::string& path) {
  std::vector<std::uint8_t> encoded;
  bool ok = false;
  try {
    ok = cv::imencode(std::filesystem::path(path).extension().string(), image, encoded);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot encode the image: " + e.what());
  }
  if (!ok) throw std::runtime_error(path + ": cannot encode the image (no encoder)");
  base::WriteFileAtomic(
      path, std::string_view(reinterpret_cast<const char*>(encoded.data()), encoded.size()));
}

// ---------------------------------------------------------------------------------------------
// Panel

Panel::Panel(Figure& figure, cv::Rect2d outer)
    : fig_(figure),
      outer_(figure.ToDraw(outer.x), figure.ToDraw(outer.y), figure.ToDraw(outer.width),
             figure.ToDraw(outer.height)),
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

void Panel::Layout() {
  const PlotStyle& st = fig_.style();
  const double pad = fig_.ToDraw(st.padding_px);
  const double tick = fig_.ToDraw(st.tick_length_px);
  const double body_h = fig_.TextSize("0", TextRole::kBody).height;
  const double label_h = fig_.TextSize("Ag", TextRole::kLabel).height;
  const double title_h = fig_.TextSize("Ag", TextRole::kTitle).height;

  const auto [rx_lo, rx_hi] = RawRange(data_x_lo_, data_x_hi_, false);
  const auto [ry_lo, ry_hi] = RawRange(data_y_lo_, data_y_hi_, log_y_);
  int target_x = st.target_ticks, target_y = st.target_ticks;
  double left = 0, right = pad, bottom = 0;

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
    auto y_label_text = [&](double v) {
      return log_y_ ? FormatLogTick(v) : FormatTick(v, y_ticks_.decimals);
    };
    auto x_label_text = [&](size_t i) {
      return !categories_.empty() ? categories_[i]
                                  : FormatTick(x_ticks_.values[i], x_ticks_.decimals);
    };
    double y_label_w = 0;
    for (double v : y_ticks_.values) {
      y_label_w =
          std::max<double>(y_label_w, fig_.TextSize(y_label_text(v), TextRole::kBody).width);
    }
    left =
        std::max(left, pad + (y_label_.empty() ? 0 : label_h + pad) + y_label_w + pad / 2 + tick);
    bottom = std::max(bottom, tick + pad / 2 + (show_x_tick_labels_ ? body_h : 0) +
                                  (x_label_.empty() ? 0 : pad + label_h) + pad);
    if (show_x_tick_labels_ && !x_ticks_.values.empty()) {
      right = std::max(
          right,
          pad +
              fig_.TextSize(x_label_text(x_ticks_.values.size() - 1), TextRole::kBody).width / 2.0);
    }
    const double plot_w = outer_.width - left - right;
    double top = pad + (title_.empty() ? 0 : title_h + pad);
    if (!legend_.empty()) top += fig_.LegendHeight(legend_, plot_w) + pad / 2;
    const double plot_h = outer_.height - top - bottom;
    if (plot_w < 1 || plot_h < 1) {
      // Reachable from the config (a small panel, a large font): the user's to fix, not a bug.
      throw std::runtime_error(
          "render: a panel of " + std::to_string(int(outer_.width / fig_.k())) + " x " +
          std::to_string(int(outer_.height / fig_.k())) +
          " px is too small for its text; raise render.panel_width_px / render.panel_height_px "
          "or lower render.font_scale");
    }
    plot_ = cv::Rect(static_cast<int>(std::lround(outer_.x + left)),
                     static_cast<int>(std::lround(outer_.y + top)),
                     static_cast<int>(std::lround(plot_w)), static_cast<int>(std::lround(plot_h)));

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
        total += fig_.TextSize(x_label_text(i), TextRole::kBody).width + pad;
      }
      if (total > plot_.width) {
        --target_x;
        crowded = true;
      }
    }
    if (!log_y_ && target_y > 1 &&
        y_ticks_.values.size() * body_h * (1 + kMinLabelGapEm) > plot_.height) {
      --target_y;
      crowded = true;
    }
    double y_label_w_now = 0;
    for (double v : y_ticks_.values) {
      y_label_w_now =
          std::max<double>(y_label_w_now, fig_.TextSize(y_label_text(v), TextRole::kBody).width);
    }
    const bool margins_hold = y_label_w_now <= y_label_w;
    if (!crowded && margins_hold && pass > 0) break;
  }

  // Background and grid.
  roi_ = fig_.image()(plot_);
  roi_.setTo(ToBgr(st.background));
  const int thin = Thickness(fig_.ToDraw(st.thin_line_px));
  for (double v : x_ticks_.values) {
    if (!categories_.empty()) break;  // bars need no vertical grid
    const double px = ToPixel(v, y_lo_).x - plot_.x;
    cv::line(roi_, cv::Point(int(std::lround(px)), 0),
             cv::Point(int(std::lround(px)), plot_.height), ToBgr(st.grid), thin, cv::LINE_8);
  }
  for (double v : y_ticks_.values) {
    const double py = ToPixel(x_lo_, v).y - plot_.y;
    cv::line(roi_, cv::Point(0, int(std::lround(py))), cv::Point(plot_.width, int(std::lround(py))),
             ToBgr(st.grid), thin, cv::LINE_8);
  }
  laid_out_ = true;
}

double Panel::YValue(double y) const {
  return log_y_ ? std::log10(y) : y;
}

cv::Point2d Panel::ToPixel(double x, double y) const {
  const double ylo = YValue(y_lo_), yhi = YValue(y_hi_);
  const double px = plot_.x + (x - x_lo_) / (x_hi_ - x_lo_) * plot_.width;
  const double py = plot_.y + (yhi - YValue(y)) / (yhi - ylo) * plot_.height;
  return {px, py};
}

cv::Point Panel::Fixed(cv::Point2d p) const {
  // Pixel centres: OpenCV's integer coordinate i is the centre of pixel i, the mapping's edge-based
  // coordinate u lies in pixel floor(u), centre floor(u) + 0.5 → subtract half a pixel.
  const double x = std::clamp((p.x - plot_.x - 0.5) * kShiftScale, -kMaxCoord, kMaxCoord);
  const double y = std::clamp((p.y - plot_.y - 0.5) * kShiftScale, -kMaxCoord, kMaxCoord);
  return {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))};
}

void Panel::Segments(const std::vector<cv::Point2d>& pts, Rgb color, double width_px, bool dashed) {
  if (pts.empty()) return;
  const int w = Thickness(fig_.ToDraw(width_px));
  const cv::Scalar c = ToBgr(color);
  if (pts.size() == 1) {
    cv::circle(roi_, Fixed(pts[0]), static_cast<int>(w * kShiftScale / 2), c, cv::FILLED,
               cv::LINE_AA, kShift);
    return;
  }
  if (!dashed) {
    std::vector<cv::Point> fixed;
    fixed.reserve(pts.size());
    for (const auto& p : pts) fixed.push_back(Fixed(p));
    cv::polylines(roi_, fixed, false, c, w, cv::LINE_AA, kShift);
    return;
  }
  const double on = kDashOn * w, off = kDashOff * w;
  double phase = 0;  // distance into the current on+off period
  for (size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d a = pts[i - 1], d = pts[i] - pts[i - 1];
    const double len = std::hypot(d.x, d.y);
    double s = 0;
    while (s < len) {
      const bool drawing = phase < on;
      const double step = std::min(len - s, drawing ? on - phase : on + off - phase);
      if (drawing) {
        cv::line(roi_, Fixed(a + d * (s / len)), Fixed(a + d * ((s + step) / len)), c, w,
                 cv::LINE_AA, kShift);
      }
      s += step;
      phase = std::fmod(phase + step, on + off);
    }
  }
}

void Panel::Line(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
                 double width_px, bool dashed) {
  GAITLAB_DEMAND(laid_out_ && x.size() == y.size());
  std::vector<cv::Point2d> run;
  for (size_t i = 0; i <= x.size(); ++i) {
    const bool ok =
        i < x.size() && std::isfinite(x[i]) && std::isfinite(y[i]) && (!log_y_ || y[i] > 0);
    if (ok) {
      run.push_back(ToPixel(x[i], y[i]));
    } else {
      Segments(run, color, width_px, dashed);
      run.clear();
    }
  }
}

void Panel::Markers(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
                    double radius_px, bool filled) {
  GAITLAB_DEMAND(laid_out_ && x.size() == y.size());
  const int r = static_cast<int>(std::lround(fig_.ToDraw(radius_px) * kShiftScale));
  const int w = Thickness(fig_.ToDraw(fig_.style().thin_line_px));
  // A marker on the plot's edge (a rate of 0 or 1, the last attempt) is drawn whole, over the
  // margin, rather than cut in half; markers outside the limits are not drawn.
  const int reach = static_cast<int>(std::ceil(fig_.ToDraw(radius_px))) + w;
  const cv::Rect grown = cv::Rect(plot_.x - reach, plot_.y - reach, plot_.width + 2 * reach,
                                  plot_.height + 2 * reach) &
                         cv::Rect(0, 0, fig_.image().cols, fig_.image().rows);
  cv::Mat canvas = fig_.image()(grown);
  const cv::Point offset((plot_.x - grown.x) * (1 << kShift), (plot_.y - grown.y) * (1 << kShift));
  const double eps = kTickEpsilon * (x_hi_ - x_lo_);
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || (log_y_ && y[i] <= 0)) continue;
    const bool inside_y =
        log_y_ ? (y[i] >= y_lo_ * (1 - kTickEpsilon) && y[i] <= y_hi_ * (1 + kTickEpsilon))
               : (y[i] >= std::min(y_lo_, y_hi_) - kTickEpsilon * std::abs(y_hi_ - y_lo_) &&
                  y[i] <= std::max(y_lo_, y_hi_) + kTickEpsilon * std::abs(y_hi_ - y_lo_));
    if (x[i] < x_lo_ - eps || x[i] > x_hi_ + eps || !inside_y) continue;
    cv::circle(canvas, Fixed(ToPixel(x[i], y[i])) + offset, r, ToBgr(color),
               filled ? cv::FILLED : w, cv::LINE_AA, kShift);
  }
}

void Panel::VSpan(double x0, double x1, Rgb color) {
  GAITLAB_DEMAND(laid_out_);
  const double a = ToPixel(x0, y_lo_).x - plot_.x, b = ToPixel(x1, y_lo_).x - plot_.x;
  const int l = static_cast<int>(std::lround(std::clamp(std::min(a, b), 0.0, double(plot_.width))));
  const int r = static_cast<int>(std::lround(std::clamp(std::max(a, b), 0.0, double(plot_.width))));
  if (r <= l) return;
  roi_(cv::Rect(l, 0, r - l, plot_.height)).setTo(ToBgr(color));
}

void Panel::HLine(double y, Rgb color, double width_px, bool dashed) {
  Line({x_lo_, x_hi_}, {y, y}, color, width_px, dashed);
}

void Panel::VLine(double x, Rgb color, double width_px, bool dashed) {
  Line({x, x}, {y_lo_, y_hi_}, color, width_px, dashed);
}

void Panel::FillPolygon(const std::vector<double>& x, const std::vector<double>& y, Rgb color) {
  GAITLAB_DEMAND(laid_out_ && x.size() == y.size());
  std::vector<cv::Point> pts;
  for (size_t i = 0; i < x.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) pts.push_back(Fixed(ToPixel(x[i], y[i])));
  }
  if (pts.size() < 3) return;
  std::vector<std::vector<cv::Point>> polys{pts};
  cv::fillPoly(roi_, polys, ToBgr(color), cv::LINE_AA, kShift);
}

void Panel::Band(const std::vector<double>& x, const std::vector<double>& lo,
                 const std::vector<double>& hi, Rgb color) {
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
    FillPolygon(px, py, color);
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

void Panel::Box(double x0, double y0, double x1, double y1, Rgb fill, Rgb outline,
                double outline_px) {
  FillPolygon({x0, x1, x1, x0}, {y0, y0, y1, y1}, fill);
  if (outline_px > 0) Line({x0, x1, x1, x0, x0}, {y0, y0, y1, y1, y0}, outline, outline_px);
}

void Panel::ErrorBar(double x, double lo, double hi, Rgb color, double width_px,
                     double half_cap_px) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return;
  const double cap = half_cap_px / (plot_.width / fig_.k()) * (x_hi_ - x_lo_);
  Line({x, x}, {lo, hi}, color, width_px);
  Line({x - cap, x + cap}, {lo, lo}, color, width_px);
  Line({x - cap, x + cap}, {hi, hi}, color, width_px);
}

void Panel::Annotate(double x, double y, const std::string& text, HAlign h, VAlign v, Rgb color) {
  const cv::Size s = fig_.TextSize(text, TextRole::kBody);
  cv::Point2d p = ToPixel(x, y);
  if (h == HAlign::kCenter) p.x -= s.width / 2.0;
  if (h == HAlign::kRight) p.x -= s.width;
  if (v == VAlign::kCenter) p.y -= s.height / 2.0;
  if (v == VAlign::kBottom) p.y -= s.height;
  p.x = std::clamp<double>(p.x, plot_.x, std::max(plot_.x, plot_.x + plot_.width - s.width));
  p.y = std::clamp<double>(p.y, plot_.y, std::max(plot_.y, plot_.y + plot_.height - s.height));
  fig_.DrawText(text, p, HAlign::kLeft, VAlign::kTop, TextRole::kBody, color);
}

void Panel::Finish() {
  GAITLAB_DEMAND(laid_out_);
  const PlotStyle& st = fig_.style();
  const double pad = fig_.ToDraw(st.padding_px);
  const double tick = fig_.ToDraw(st.tick_length_px);
  const int thin = Thickness(fig_.ToDraw(st.thin_line_px));
  const cv::Scalar fg = ToBgr(st.foreground);
  cv::Mat& img = fig_.image();

  // Frame and ticks, outward so they never hide data.
  cv::rectangle(img, plot_, fg, thin, cv::LINE_8);
  const int bottom = plot_.y + plot_.height;
  double x_label_bottom = bottom + tick;
  for (size_t i = 0; i < x_ticks_.values.size(); ++i) {
    const int px = static_cast<int>(std::lround(ToPixel(x_ticks_.values[i], y_lo_).x));
    cv::line(img, {px, bottom}, {px, static_cast<int>(bottom + tick)}, fg, thin, cv::LINE_8);
    if (!show_x_tick_labels_) continue;
    const std::string label =
        !categories_.empty() ? categories_[i] : FormatTick(x_ticks_.values[i], x_ticks_.decimals);
    const cv::Rect r = fig_.DrawText(label, {double(px), bottom + tick + pad / 2}, HAlign::kCenter,
                                     VAlign::kTop, TextRole::kBody, st.foreground);
    x_label_bottom = std::max<double>(x_label_bottom, r.y + r.height);
  }
  double y_label_left = plot_.x - tick;
  for (double v : y_ticks_.values) {
    const int py = static_cast<int>(std::lround(ToPixel(x_lo_, v).y));
    cv::line(img, {static_cast<int>(plot_.x - tick), py}, {plot_.x, py}, fg, thin, cv::LINE_8);
    const std::string label = log_y_ ? FormatLogTick(v) : FormatTick(v, y_ticks_.decimals);
    const cv::Rect r = fig_.DrawText(label, {plot_.x - tick - pad / 2, double(py)}, HAlign::kRight,
                                     VAlign::kCenter, TextRole::kBody, st.foreground);
    y_label_left = std::min<double>(y_label_left, r.x);
  }

  // Axis titles.
  if (!x_label_.empty()) {
    fig_.DrawText(x_label_, {plot_.x + plot_.width / 2.0, x_label_bottom + pad}, HAlign::kCenter,
                  VAlign::kTop, TextRole::kLabel, st.foreground);
  }
  if (!y_label_.empty()) {
    fig_.DrawText(y_label_, {y_label_left - pad, plot_.y + plot_.height / 2.0}, HAlign::kRight,
                  VAlign::kCenter, TextRole::kLabel, st.foreground, /*vertical=*/true);
  }

  // Title and legend above the plot.
  double y = outer_.y + pad;
  if (!title_.empty()) {
    // A title wider than its panel steps down a text size, then stays inside the panel: it must
    // not run into the next panel's title.
    TextRole role = TextRole::kTitle;
    const double room = outer_.width - 2 * pad;
    if (fig_.TextSize(title_, role).width > room) role = TextRole::kLabel;
    if (fig_.TextSize(title_, role).width > room) role = TextRole::kBody;
    const double w = fig_.TextSize(title_, role).width;
    const double cx =
        std::clamp(plot_.x + plot_.width / 2.0, outer_.x + pad + w / 2,
                   std::max(outer_.x + pad + w / 2, outer_.x + outer_.width - pad - w / 2));
    const cv::Rect r =
        fig_.DrawText(title_, {cx, y}, HAlign::kCenter, VAlign::kTop, role, st.foreground);
    y = std::max<double>(r.y + r.height, y + fig_.TextSize("Ag", TextRole::kTitle).height) + pad;
  }
  if (!legend_.empty()) fig_.DrawLegend(legend_, {double(plot_.x), y}, plot_.width);
}

}  // namespace render::detail
