#pragma once
/// Internal to render: the back ends a figure draws into. A Figure (canvas.h) hands every drawing
/// call to one Surface per output format, so the PNG, the PDF and the SVG come from the same calls.
/// Coordinates are points (1/72 in), y down, origin at the top left.
///   raster: cairo's image surface (the PNG, video frames, the live page's JPEG);
///   PDF:    cairo's PDF surface (text stays text: embedded DejaVu subsets with their Unicode);
///   SVG:    a writer of render's own, text as <text> elements (cairo's SVG surface would write
///           every glyph as a path).

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "render/plot_style.h"
#include "render/text.h"

namespace render::detail {

struct Pt {
  double x = 0.0;
  double y = 0.0;
  friend Pt operator+(Pt a, Pt b) { return {a.x + b.x, a.y + b.y}; }
  friend Pt operator-(Pt a, Pt b) { return {a.x - b.x, a.y - b.y}; }
};

struct Box {
  double x = 0.0;
  double y = 0.0;
  double width = 0.0;
  double height = 0.0;
  double right() const { return x + width; }
  double bottom() const { return y + height; }
};

enum class HAlign { kLeft, kCenter, kRight };
enum class VAlign { kTop, kCenter, kBottom };

struct Stroke {
  Rgb color;
  double width_pt = 1.0;
  std::vector<double> dash_pt;  ///< on, off, … lengths; empty: solid
  bool round = true;            ///< round joins and caps (data) or miter and butt (frames)
};

/// How a shape is drawn: filled, stroked, or both (fill first).
struct Paint {
  std::optional<Rgb> fill;
  double fill_opacity = 1.0;
  std::optional<Stroke> stroke;
};

class Surface {
 public:
  virtual ~Surface() = default;
  /// A polyline, or a polygon when closed (an open path may still be filled).
  virtual void DrawPath(std::span<const Pt> points, bool closed, const Paint& paint) = 0;
  virtual void DrawCircle(Pt centre, double radius_pt, const Paint& paint) = 0;
  /// A laid-out line whose baseline starts at origin; vertical reads bottom to top, turned about
  /// the origin. align says where the line's box was aligned, so that a viewer with another font
  /// keeps a centred or right-aligned label in place.
  virtual void DrawText(const TextLine& line, Pt origin, HAlign align, bool vertical,
                        Rgb color) = 0;
  /// Clips what follows to box until the matching PopClip.
  virtual void PushClip(const Box& box) = 0;
  virtual void PopClip() = 0;
  /// The file's bytes, once the last call has been drawn.
  virtual std::string Encode() = 0;
};

/// A raster surface: its pixels stay readable (video frames, the live page, tests).
class RasterSurface : public Surface {
 public:
  virtual int width_px() const = 0;
  virtual int height_px() const = 0;
  /// Rows top to bottom, `stride_bytes()` apart, 4 bytes a pixel: B, G, R and an unused byte.
  virtual const std::uint8_t* bgrx() const = 0;
  virtual int stride_bytes() const = 0;
  /// Overwrites this surface's pixels with another of the same size (a background drawn once).
  virtual void CopyPixelsFrom(const RasterSurface& other) = 0;
};

/// width_pt × height_pt at px_per_pt, filled with background. Encode() gives PNG bytes.
std::unique_ptr<RasterSurface> MakeRasterSurface(double width_pt, double height_pt,
                                                 double px_per_pt, Rgb background);
/// A one-page PDF of width_pt × height_pt, filled with background.
std::unique_ptr<Surface> MakePdfSurface(double width_pt, double height_pt, Rgb background);
/// An SVG document of width_pt × height_pt (its width and height in mm), filled with background.
std::unique_ptr<Surface> MakeSvgSurface(double width_pt, double height_pt, Rgb background);

/// The pixel size of width_pt at px_per_pt, as MakeRasterSurface rounds it.
int PixelsFor(double length_pt, double px_per_pt);

}  // namespace render::detail
