#pragma once
/// Internal to render: figure text. A label is written in a small markup and laid out in DejaVu
/// Sans (Debian's fonts-dejavu-core), the one font every back end draws or names, so that the PNG,
/// the PDF and the SVG place every glyph alike.
///
/// Markup: plain text is upright. Between `$` signs is a formula: letters (Latin and Greek) are
/// italic, digits and signs upright, `_x` or `_{xy}` is a subscript, `^x` or `^{xy}` a superscript.
/// `\$` is a dollar sign and `\\` a backslash, in or out of a formula. So "$x_W$ (mm)" is x with a
/// subscript W, and "$|τ_1| − |τ_2|$ (N·m)" the torque difference of motors 1 and 2. Text that
/// comes from a user (a run's name, a table cell) goes through EscapeMarkup first.

#include <string>
#include <string_view>
#include <vector>

namespace render::detail {

enum class FontStyle { kRegular, kItalic };
enum class Script { kNormal, kSub, kSup };

/// A stretch of a label in one style and script level.
struct MarkupRun {
  std::string text;  ///< UTF-8
  FontStyle style = FontStyle::kRegular;
  Script script = Script::kNormal;
  friend bool operator==(const MarkupRun&, const MarkupRun&) = default;
};

/// The runs of a label, neighbours of the same style and script merged.
std::vector<MarkupRun> ParseMarkup(std::string_view markup);
/// Markup that shows `text` verbatim.
std::string EscapeMarkup(std::string_view text);
/// The characters a reader sees (what pdftotext extracts): the markup's runs joined.
std::string PlainText(std::string_view markup);

/// A run placed on its line, pt. x is from the line's start, dy the baseline's shift (down
/// positive, as y runs in a figure).
struct PlacedRun {
  std::string text;
  FontStyle style = FontStyle::kRegular;
  double size_pt = 0.0;
  double x_pt = 0.0;
  double dy_pt = 0.0;
};

/// A laid-out label: its runs and its box around the baseline, pt.
struct TextLine {
  std::vector<PlacedRun> runs;
  double width_pt = 0.0;    ///< advance of the whole line
  double ascent_pt = 0.0;   ///< box above the baseline
  double descent_pt = 0.0;  ///< box below the baseline
  double height_pt() const { return ascent_pt + descent_pt; }
};

/// Lays out a label at size_pt. Widths are unhinted font advances, the same at every resolution.
/// @throws std::runtime_error when DejaVu Sans is not installed (it names the package).
TextLine LayOutText(std::string_view markup, double size_pt);

/// The font family the SVG names.
inline constexpr const char* kFontFamily = "DejaVu Sans";

}  // namespace render::detail
