// Figure text: the markup's runs (italic symbols, sub- and superscripts, escapes) and their layout
// in DejaVu Sans (advances add up, a subscript is smaller and lower).

#include "render/text.h"

#include <gtest/gtest.h>

namespace render::detail {
namespace {

using R = MarkupRun;
constexpr FontStyle kUp = FontStyle::kRegular;
constexpr FontStyle kIt = FontStyle::kItalic;

TEST(Markup, PlainTextIsOneUprightRun) {
  EXPECT_EQ(ParseMarkup("time (s)"), (std::vector<R>{{"time (s)", kUp, Script::kNormal}}));
  // Outside a formula an underscore is an underscore (run names have them).
  EXPECT_EQ(ParseMarkup("fig3_cycloid"), (std::vector<R>{{"fig3_cycloid", kUp, Script::kNormal}}));
  EXPECT_TRUE(ParseMarkup("").empty());
}

TEST(Markup, AFormulaSetsLettersInItalicAndScripts) {
  EXPECT_EQ(ParseMarkup("$x_W$ (mm)"), (std::vector<R>{{"x", kIt, Script::kNormal},
                                                       {"W", kIt, Script::kSub},
                                                       {" (mm)", kUp, Script::kNormal}}));
  // Greek letters are letters; digits and signs stay upright; a group is one subscript.
  EXPECT_EQ(ParseMarkup("$|\u03C4_1| \u2212 |\u03C4_{ij}|$"),
            (std::vector<R>{{"|", kUp, Script::kNormal},
                            {"\u03C4", kIt, Script::kNormal},
                            {"1", kUp, Script::kSub},
                            {"| \u2212 |", kUp, Script::kNormal},
                            {"\u03C4", kIt, Script::kNormal},
                            {"ij", kIt, Script::kSub},
                            {"|", kUp, Script::kNormal}}));
  EXPECT_EQ(ParseMarkup("$10^{\u22125}$"),
            (std::vector<R>{{"10", kUp, Script::kNormal}, {"\u22125", kUp, Script::kSup}}));
}

TEST(Markup, EscapedTextShowsVerbatim) {
  for (const std::string s : {"cost $5", "a\\b", "$x_1$", "plain", "\\$"}) {
    EXPECT_EQ(PlainText(EscapeMarkup(s)), s) << s;
    const auto runs = ParseMarkup(EscapeMarkup(s));
    for (const auto& r : runs) {
      EXPECT_EQ(r.style, kUp) << s;
      EXPECT_EQ(r.script, Script::kNormal) << s;
    }
  }
}

TEST(Layout, AdvancesAddUpAndScriptsAreSmallerAndShifted) {
  const TextLine x = LayOutText("$x$", 10);
  const TextLine w = LayOutText("W", 10);
  const TextLine xw = LayOutText("$x_W$", 10);
  ASSERT_EQ(xw.runs.size(), 2u);
  EXPECT_GT(x.width_pt, 3.0);  // DejaVu's x is about 0.59 em
  EXPECT_LT(x.width_pt, 8.0);
  EXPECT_DOUBLE_EQ(xw.runs[1].x_pt, x.width_pt);
  EXPECT_LT(xw.runs[1].size_pt, 10.0);
  EXPECT_GT(xw.runs[1].dy_pt, 0.0);                 // below the baseline (y runs down)
  EXPECT_LT(xw.width_pt, x.width_pt + w.width_pt);  // the subscript W is narrower than a W
  EXPECT_GT(xw.descent_pt, x.descent_pt);           // and reaches lower
  // Twice the size, twice the width: unhinted advances scale.
  EXPECT_NEAR(LayOutText("torque (N\u00B7m)", 20).width_pt,
              2 * LayOutText("torque (N\u00B7m)", 10).width_pt, 1e-6);
  // An empty label still has a line's height.
  EXPECT_GT(LayOutText("", 10).height_pt(), 10.0);
}

}  // namespace
}  // namespace render::detail
