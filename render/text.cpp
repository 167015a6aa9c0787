#include "render/text.h"

// Label markup, and its layout in DejaVu Sans (fontconfig finds the files, cairo measures).

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include <cairo-ft.h>
#include <fontconfig/fontconfig.h>

#include "render/cairo_fonts.h"

namespace render::detail {
namespace {

constexpr double kScriptSize = 0.7;  // sub- and superscripts, in the label's size
constexpr double kSubDrop = 0.18;    // subscript baseline below the line's, in the label's size
constexpr double kSupRise = 0.38;    // superscript baseline above the line's, in the label's size
constexpr const char* kFontPackage = "fonts-dejavu-core";

// Length of the UTF-8 sequence that starts with byte c (1 for a stray continuation byte).
size_t CharLength(unsigned char c) {
  if (c >= 0xF0) return 4;
  if (c >= 0xE0) return 3;
  if (c >= 0xC0) return 2;
  return 1;
}

// Latin and Greek letters are set in italic in a formula (U+0370–U+03FF start with 0xCD–0xCF).
bool IsLetter(std::string_view ch) {
  const unsigned char c = static_cast<unsigned char>(ch[0]);
  if (ch.size() == 1) return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
  return ch.size() == 2 && c >= 0xCD && c <= 0xCF;
}

class Parser {
 public:
  explicit Parser(std::string_view s) : s_(s) {}

  std::vector<MarkupRun> Parse() {
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '\\' && i_ + 1 < s_.size() && (s_[i_ + 1] == '$' || s_[i_ + 1] == '\\')) {
        Emit(s_.substr(i_ + 1, 1), Script::kNormal);
        i_ += 2;
      } else if (c == '$') {
        math_ = !math_;
        ++i_;
      } else if (math_ && (c == '_' || c == '^') && i_ + 1 < s_.size()) {
        const Script script = c == '_' ? Script::kSub : Script::kSup;
        ++i_;
        std::string_view group;
        if (s_[i_] == '{') {
          const size_t close = s_.find('}', i_);
          const size_t end = close == std::string_view::npos ? s_.size() : close;
          group = s_.substr(i_ + 1, end - i_ - 1);
          i_ = std::min(s_.size(), end + 1);
        } else {
          group = s_.substr(i_, CharLength(static_cast<unsigned char>(s_[i_])));
          i_ += group.size();
        }
        for (size_t j = 0; j < group.size();) {
          const size_t n = std::min(group.size() - j, CharLength(group[j]));
          Emit(group.substr(j, n), script);
          j += n;
        }
      } else {
        const size_t n = std::min(s_.size() - i_, CharLength(static_cast<unsigned char>(c)));
        Emit(s_.substr(i_, n), Script::kNormal);
        i_ += n;
      }
    }
    return std::move(runs_);
  }

 private:
  void Emit(std::string_view ch, Script script) {
    const FontStyle style = math_ && IsLetter(ch) ? FontStyle::kItalic : FontStyle::kRegular;
    if (!runs_.empty() && runs_.back().style == style && runs_.back().script == script) {
      runs_.back().text += ch;
    } else {
      runs_.push_back({std::string(ch), style, script});
    }
  }

  std::string_view s_;
  size_t i_ = 0;
  bool math_ = false;
  std::vector<MarkupRun> runs_;
};

struct FontSet {
  std::array<cairo_font_face_t*, 2> faces{};
  cairo_font_options_t* options = nullptr;
};

// The file of DejaVu Sans in a style, by fontconfig; a substitute family is refused, so that every
// machine draws the same glyphs.
std::string FontFile(FontStyle style) {
  FcPattern* want = FcPatternCreate();
  FcPatternAddString(want, FC_FAMILY, reinterpret_cast<const FcChar8*>(kFontFamily));
  FcPatternAddInteger(want, FC_SLANT,
                      style == FontStyle::kItalic ? FC_SLANT_ITALIC : FC_SLANT_ROMAN);
  FcPatternAddInteger(want, FC_WEIGHT, FC_WEIGHT_REGULAR);
  FcPatternAddInteger(want, FC_WIDTH, FC_WIDTH_NORMAL);
  FcConfigSubstitute(nullptr, want, FcMatchPattern);
  FcDefaultSubstitute(want);
  FcResult result = FcResultNoMatch;
  FcPattern* match = FcFontMatch(nullptr, want, &result);
  FcPatternDestroy(want);
  FcChar8* family = nullptr;
  FcChar8* file = nullptr;
  int slant = FC_SLANT_ROMAN;
  const bool found = match != nullptr &&
                     FcPatternGetString(match, FC_FAMILY, 0, &family) == FcResultMatch &&
                     FcPatternGetString(match, FC_FILE, 0, &file) == FcResultMatch &&
                     FcPatternGetInteger(match, FC_SLANT, 0, &slant) == FcResultMatch &&
                     std::string_view(reinterpret_cast<const char*>(family)) == kFontFamily &&
                     (slant != FC_SLANT_ROMAN) == (style == FontStyle::kItalic);
  const std::string path = found ? reinterpret_cast<const char*>(file) : "";
  if (match != nullptr) FcPatternDestroy(match);
  if (!found) {
    throw std::runtime_error(std::string("render: the font '") + kFontFamily +
                             (style == FontStyle::kItalic ? " Oblique" : "") +
                             "' is not installed (Debian package " + kFontPackage +
                             "; cmake/install-deps.sh installs it)");
  }
  return path;
}

FontSet LoadFonts() {
  if (!FcInit()) throw std::runtime_error("render: fontconfig does not initialise");
  FontSet set;
  for (FontStyle style : {FontStyle::kRegular, FontStyle::kItalic}) {
    // A pattern with only the file: cairo then takes no hinting from the system's fonts.conf.
    const std::string file = FontFile(style);
    FcPattern* p = FcPatternCreate();
    FcPatternAddString(p, FC_FILE, reinterpret_cast<const FcChar8*>(file.c_str()));
    FcPatternAddInteger(p, FC_INDEX, 0);
    set.faces[static_cast<int>(style)] = cairo_ft_font_face_create_for_pattern(p);
    FcPatternDestroy(p);
  }
  set.options = cairo_font_options_create();
  cairo_font_options_set_hint_metrics(set.options, CAIRO_HINT_METRICS_OFF);
  cairo_font_options_set_hint_style(set.options, CAIRO_HINT_STYLE_NONE);
  cairo_font_options_set_antialias(set.options, CAIRO_ANTIALIAS_GRAY);
  return set;
}

// Loaded on first use and kept for the program's life (cairo's caches hold them anyway).
const FontSet& Fonts() {
  static const FontSet set = LoadFonts();
  return set;
}

// The scaled font of a style at size_pt, in pt units (an identity device transform).
cairo_scaled_font_t* ScaledFont(FontStyle style, double size_pt) {
  cairo_matrix_t font_matrix, ctm;
  cairo_matrix_init_scale(&font_matrix, size_pt, size_pt);
  cairo_matrix_init_identity(&ctm);
  return cairo_scaled_font_create(CairoFontFace(style), &font_matrix, &ctm, CairoFontOptions());
}

}  // namespace

std::vector<MarkupRun> ParseMarkup(std::string_view markup) {
  return Parser(markup).Parse();
}

std::string EscapeMarkup(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '$' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

std::string PlainText(std::string_view markup) {
  std::string out;
  for (const MarkupRun& r : ParseMarkup(markup)) out += r.text;
  return out;
}

cairo_font_face_t* CairoFontFace(FontStyle style) {
  return Fonts().faces[static_cast<int>(style)];
}

const cairo_font_options_t* CairoFontOptions() {
  return Fonts().options;
}

TextLine LayOutText(std::string_view markup, double size_pt) {
  TextLine line;
  auto extend = [&line](FontStyle style, double size, double dy) {
    cairo_scaled_font_t* font = ScaledFont(style, size);
    cairo_font_extents_t fe;
    cairo_scaled_font_extents(font, &fe);
    cairo_scaled_font_destroy(font);
    line.ascent_pt = std::max(line.ascent_pt, fe.ascent - dy);
    line.descent_pt = std::max(line.descent_pt, fe.descent + dy);
  };
  extend(FontStyle::kRegular, size_pt, 0.0);  // an empty label still has a line's height
  for (MarkupRun& run : ParseMarkup(markup)) {
    const bool script = run.script != Script::kNormal;
    const double size = script ? size_pt * kScriptSize : size_pt;
    const double dy = run.script == Script::kSub   ? kSubDrop * size_pt
                      : run.script == Script::kSup ? -kSupRise * size_pt
                                                   : 0.0;
    cairo_scaled_font_t* font = ScaledFont(run.style, size);
    cairo_text_extents_t te;
    cairo_scaled_font_text_extents(font, run.text.c_str(), &te);
    cairo_scaled_font_destroy(font);
    extend(run.style, size, dy);
    line.runs.push_back({std::move(run.text), run.style, size, line.width_pt, dy});
    line.width_pt += te.x_advance;
  }
  return line;
}

}  // namespace render::detail
