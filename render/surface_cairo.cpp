// The cairo back ends: the raster (image) surface and the PDF surface, drawn by the same calls.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string>

#include <cairo-pdf.h>
#include <cairo.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/cairo_fonts.h"
#include "render/surface.h"

namespace render::detail {
namespace {

constexpr double kMiterLimit = 4.0;  // frames' corners: square, never spiky
constexpr int kPngCompression = 1;   // zlib's level: the fastest

void SetColour(cairo_t* cr, Rgb c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, alpha);
}

// Collects what cairo writes to a stream (the PDF).
cairo_status_t AppendBytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// What both cairo back ends draw with: `Interface` is Surface or RasterSurface, and the drawing
// calls are cairo's whatever the target.
template <class Interface>
class CairoSurface : public Interface {
 public:
  void DrawPath(std::span<const Pt> p, bool closed, const Paint& paint) override {
    Path(p, closed, paint);
  }
  void DrawCircle(Pt c, double r, const Paint& paint) override { Circle(c, r, paint); }
  void DrawText(const TextLine& line, Pt origin, HAlign, bool vertical, Rgb color) override {
    Text(line, origin, vertical, color);
  }
  void PushClip(const Box& box) override { Clip(box); }
  void PopClip() override { Unclip(); }

 protected:
  void Begin(cairo_surface_t* surface, double scale, double width_pt, double height_pt,
             Rgb background) {
    surface_ = surface;
    cr_ = cairo_create(surface_);
    if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error(std::string("render: cairo cannot draw: ") +
                               cairo_status_to_string(cairo_status(cr_)));
    }
    cairo_scale(cr_, scale, scale);
    cairo_set_font_options(cr_, CairoFontOptions());
    cairo_set_miter_limit(cr_, kMiterLimit);
    SetColour(cr_, background);
    cairo_rectangle(cr_, 0, 0, width_pt, height_pt);
    cairo_fill(cr_);
  }
  ~CairoSurface() { Release(); }
  void Release() {
    if (cr_ != nullptr) cairo_destroy(cr_);
    if (surface_ != nullptr) cairo_surface_destroy(surface_);
    cr_ = nullptr;
    surface_ = nullptr;
  }

  void Path(std::span<const Pt> points, bool closed, const Paint& paint) {
    if (points.empty()) return;
    cairo_new_path(cr_);
    cairo_move_to(cr_, points[0].x, points[0].y);
    for (size_t i = 1; i < points.size(); ++i) cairo_line_to(cr_, points[i].x, points[i].y);
    if (closed) cairo_close_path(cr_);
    Render(paint);
  }
  void Circle(Pt c, double r, const Paint& paint) {
    cairo_new_path(cr_);
    cairo_arc(cr_, c.x, c.y, r, 0, 2 * std::numbers::pi);
    cairo_close_path(cr_);
    Render(paint);
  }
  void Text(const TextLine& line, Pt origin, bool vertical, Rgb color) {
    cairo_save(cr_);
    cairo_translate(cr_, origin.x, origin.y);
    if (vertical) cairo_rotate(cr_, -std::numbers::pi / 2);
    SetColour(cr_, color);
    for (const PlacedRun& run : line.runs) {
      cairo_set_font_face(cr_, CairoFontFace(run.style));
      cairo_set_font_size(cr_, run.size_pt);
      cairo_move_to(cr_, run.x_pt, run.dy_pt);
      cairo_show_text(cr_, run.text.c_str());
    }
    cairo_restore(cr_);
  }
  void Clip(const Box& box) {
    cairo_save(cr_);
    cairo_rectangle(cr_, box.x, box.y, box.width, box.height);
    cairo_clip(cr_);
  }
  void Unclip() { cairo_restore(cr_); }
  void Check() const {
    if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error(std::string("render: cairo failed: ") +
                               cairo_status_to_string(cairo_status(cr_)));
    }
  }

  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;

 private:
  void Render(const Paint& paint) {
    if (paint.fill) {
      SetColour(cr_, *paint.fill, paint.fill_opacity);
      if (paint.stroke) {
        cairo_fill_preserve(cr_);
      } else {
        cairo_fill(cr_);
      }
    }
    if (paint.stroke) {
      const Stroke& s = *paint.stroke;
      SetColour(cr_, s.color);
      cairo_set_line_width(cr_, s.width_pt);
      cairo_set_line_join(cr_, s.round ? CAIRO_LINE_JOIN_ROUND : CAIRO_LINE_JOIN_MITER);
      cairo_set_line_cap(cr_, s.round ? CAIRO_LINE_CAP_ROUND : CAIRO_LINE_CAP_BUTT);
      cairo_set_dash(cr_, s.dash_pt.data(), static_cast<int>(s.dash_pt.size()), 0);
      cairo_stroke(cr_);
    }
    cairo_new_path(cr_);
  }
};

class CairoRaster final : public CairoSurface<RasterSurface> {
 public:
  CairoRaster(double width_pt, double height_pt, double px_per_pt, Rgb background) {
    const int w = PixelsFor(width_pt, px_per_pt), h = PixelsFor(height_pt, px_per_pt);
    Begin(cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h), px_per_pt, width_pt, height_pt,
          background);
  }
  std::string Encode() override {
    Check();
    cairo_surface_flush(surface_);
    // OpenCV's encoder at zlib's fastest level: a third less time than cairo's own PNG writer
    // (zlib's default level) for files 3–13 % larger (the quick start's three figures).
    const cv::Mat bgrx(height_px(), width_px(), CV_8UC4, cairo_image_surface_get_data(surface_),
                       stride_bytes());
    cv::Mat bgr;
    cv::cvtColor(bgrx, bgr, cv::COLOR_BGRA2BGR);
    std::vector<std::uint8_t> png;
    if (!cv::imencode(".png", bgr, png, {cv::IMWRITE_PNG_COMPRESSION, kPngCompression})) {
      throw std::runtime_error("render: cannot encode the PNG");
    }
    return std::string(png.begin(), png.end());
  }
  int width_px() const override { return cairo_image_surface_get_width(surface_); }
  int height_px() const override { return cairo_image_surface_get_height(surface_); }
  const std::uint8_t* bgrx() const override {
    cairo_surface_flush(surface_);
    return cairo_image_surface_get_data(surface_);
  }
  int stride_bytes() const override { return cairo_image_surface_get_stride(surface_); }
  void CopyPixelsFrom(const RasterSurface& other) override {
    if (other.width_px() != width_px() || other.height_px() != height_px() ||
        other.stride_bytes() != stride_bytes()) {
      throw std::invalid_argument("render: copying pixels between surfaces of different sizes");
    }
    cairo_surface_flush(surface_);
    std::memcpy(cairo_image_surface_get_data(surface_), other.bgrx(),
                static_cast<size_t>(stride_bytes()) * height_px());
    cairo_surface_mark_dirty(surface_);
  }
};

class CairoPdf final : public CairoSurface<Surface> {
 public:
  CairoPdf(double width_pt, double height_pt, Rgb background) {
    Begin(cairo_pdf_surface_create_for_stream(AppendBytes, &pdf_, width_pt, height_pt), 1.0,
          width_pt, height_pt, background);
    cairo_pdf_surface_set_metadata(surface_, CAIRO_PDF_METADATA_CREATOR, "gaitlab");
  }
  // The surface goes first: destroying an unfinished one writes into pdf_.
  ~CairoPdf() override { Release(); }
  std::string Encode() override {
    Check();
    cairo_surface_finish(surface_);
    const cairo_status_t s = cairo_surface_status(surface_);
    if (s != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error(std::string("render: cannot write the PDF: ") +
                               cairo_status_to_string(s));
    }
    return std::move(pdf_);
  }

 private:
  std::string pdf_;  // filled by cairo's stream callback
};

}  // namespace

int PixelsFor(double length_pt, double px_per_pt) {
  return std::max(1, static_cast<int>(std::lround(length_pt * px_per_pt)));
}

std::unique_ptr<RasterSurface> MakeRasterSurface(double width_pt, double height_pt,
                                                 double px_per_pt, Rgb background) {
  return std::make_unique<CairoRaster>(width_pt, height_pt, px_per_pt, background);
}

std::unique_ptr<Surface> MakePdfSurface(double width_pt, double height_pt, Rgb background) {
  return std::make_unique<CairoPdf>(width_pt, height_pt, background);
}

}  // namespace render::detail
