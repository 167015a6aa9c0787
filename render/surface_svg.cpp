// The SVG back end: a writer of render's own, so that text stays <text> (a reader can select and
// search it, a journal's editor can fix a label) where cairo's SVG surface writes glyph outlines.

#include <cmath>
#include <cstdio>
#include <string>

#include "render/surface.h"

namespace render::detail {
namespace {

constexpr double kMmPerPt = 25.4 / 72.0;

// A coordinate or length: at most 3 decimals (a thousandth of a point), no trailing zeros.
std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", std::abs(v) < 5e-4 ? 0.0 : v);
  std::string s(buffer);
  s.erase(s.find_last_not_of('0') + 1);
  if (s.back() == '.') s.pop_back();
  return s;
}

std::string Hex(Rgb c) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", c.r, c.g, c.b);
  return buffer;
}

void AppendEscaped(std::string& out, std::string_view text) {
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
}

class SvgSurface final : public Surface {
 public:
  SvgSurface(double width_pt, double height_pt, Rgb background) {
    // xml:space keeps the spaces that separate a label's runs.
    svg_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"";
    svg_ += " width=\"" + Num(width_pt * kMmPerPt) + "mm\" height=\"" + Num(height_pt * kMmPerPt) +
            "mm\" viewBox=\"0 0 " + Num(width_pt) + " " + Num(height_pt) + "\" font-family=\"" +
            kFontFamily + ", sans-serif\"" + " xml:space=\"preserve\">\n";
    svg_ += "<rect width=\"" + Num(width_pt) + "\" height=\"" + Num(height_pt) + "\" fill=\"" +
            Hex(background) + "\"/>\n";
  }

  void DrawPath(std::span<const Pt> points, bool closed, const Paint& paint) override {
    if (points.empty()) return;
    svg_ += closed ? "<polygon points=\"" : "<polyline points=\"";
    for (size_t i = 0; i < points.size(); ++i) {
      if (i > 0) svg_ += ' ';
      svg_ += Num(points[i].x);
      svg_ += ',';
      svg_ += Num(points[i].y);
    }
    svg_ += '"';
    AppendPaint(paint);
    svg_ += "/>\n";
  }

  void DrawCircle(Pt c, double r, const Paint& paint) override {
    svg_ += "<circle cx=\"" + Num(c.x) + "\" cy=\"" + Num(c.y) + "\" r=\"" + Num(r) + "\"";
    AppendPaint(paint);
    svg_ += "/>\n";
  }

  void DrawText(const TextLine& line, Pt origin, HAlign align, bool vertical, Rgb color) override {
    if (line.runs.empty()) return;
    const double offset = align == HAlign::kCenter  ? line.width_pt / 2
                          : align == HAlign::kRight ? line.width_pt
                                                    : 0.0;
    const char* anchor = align == HAlign::kCenter  ? "middle"
                         : align == HAlign::kRight ? "end"
                                                   : "start";
    svg_ += "<text";
    if (vertical) {
      svg_ += " transform=\"translate(" + Num(origin.x) + " " + Num(origin.y) + ") rotate(-90)\"";
      svg_ += " x=\"" + Num(offset) + "\" y=\"0\"";
    } else {
      svg_ += " x=\"" + Num(origin.x + offset) + "\" y=\"" + Num(origin.y) + "\"";
    }
    svg_ += " font-size=\"" + Num(line.runs.front().size_pt) + "\" fill=\"" + Hex(color) + "\"";
    if (align != HAlign::kLeft) svg_ += std::string(" text-anchor=\"") + anchor + "\"";
    svg_ += '>';
    double dy = 0;
    for (const PlacedRun& run : line.runs) {
      svg_ += "<tspan";
      if (run.style == FontStyle::kItalic) svg_ += " font-style=\"italic\"";
      if (run.size_pt != line.runs.front().size_pt)
        svg_ += " font-size=\"" + Num(run.size_pt) + "\"";
      if (run.dy_pt != dy) svg_ += " dy=\"" + Num(run.dy_pt - dy) + "\"";
      dy = run.dy_pt;
      svg_ += '>';
      AppendEscaped(svg_, run.text);
      svg_ += "</tspan>";
    }
    svg_ += "</text>\n";
  }

  void PushClip(const Box& box) override {
    const std::string id = "c" + std::to_string(next_clip_++);
    svg_ += "<clipPath id=\"" + id + "\"><rect x=\"" + Num(box.x) + "\" y=\"" + Num(box.y) +
            "\" width=\"" + Num(box.width) + "\" height=\"" + Num(box.height) +
            "\"/></clipPath>\n<g clip-path=\"url(#" + id + ")\">\n";
  }
  void PopClip() override { svg_ += "</g>\n"; }

  std::string Encode() override { return svg_ + "</svg>\n"; }

 private:
  void AppendPaint(const Paint& paint) {
    svg_ += " fill=\"" + (paint.fill ? Hex(*paint.fill) : std::string("none")) + "\"";
    if (paint.fill && paint.fill_opacity < 1)
      svg_ += " fill-opacity=\"" + Num(paint.fill_opacity) + "\"";
    if (!paint.stroke) return;
    const Stroke& s = *paint.stroke;
    svg_ += " stroke=\"" + Hex(s.color) + "\" stroke-width=\"" + Num(s.width_pt) + "\"";
    // Otherwise SVG's default miter join and butt cap, with its miter limit of 4, as cairo's.
    if (s.round) svg_ += " stroke-linejoin=\"round\" stroke-linecap=\"round\"";
    if (!s.dash_pt.empty()) {
      svg_ += " stroke-dasharray=\"";
      for (size_t i = 0; i < s.dash_pt.size(); ++i) svg_ += (i > 0 ? " " : "") + Num(s.dash_pt[i]);
      svg_ += '"';
    }
  }

  std::string svg_;
  int next_clip_ = 0;
};

}  // namespace

std::unique_ptr<Surface> MakeSvgSurface(double width_pt, double height_pt, Rgb background) {
  return std::make_unique<SvgSurface>(width_pt, height_pt, background);
}

}  // namespace render::detail
