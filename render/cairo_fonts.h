#pragma once
/// Internal to render's .cpp files that draw with cairo: the DejaVu Sans faces and the font options
/// every cairo context uses, so that text measures and draws alike at every resolution.

#include <cairo.h>

#include "render/text.h"

namespace render::detail {

/// The face of a style, loaded once (found through fontconfig, read from its file).
/// @throws std::runtime_error when DejaVu Sans is not installed.
cairo_font_face_t* CairoFontFace(FontStyle style);
/// Unhinted metrics and outlines, grey anti-aliasing: a glyph's advance does not depend on the
/// resolution, so the PNG and the PDF lay out alike.
const cairo_font_options_t* CairoFontOptions();

}  // namespace render::detail
