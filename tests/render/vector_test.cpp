// The three files of one figure are one drawing: the SVG is well-formed XML whose text is <text>,
// the PDF's text is text (pdftotext finds the labels), and the PDF rendered by poppler and the SVG
// rendered by librsvg are the PNG within a pixel tolerance. The tools come from
// cmake/install-deps.sh (libxml2-utils, poppler-utils, librsvg2-bin).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/run_figures.h"

#include "tests/render/fixture.h"

namespace render {
namespace {

namespace fs = std::filesystem;

struct Command {
  int status = -1;
  std::string out;
};

// Runs a shell command, its stdout captured (stderr to the test's log).
Command Shell(const std::string& command) {
  Command c;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return c;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) c.out.append(buffer, n);
  c.status = ::pclose(pipe);
  return c;
}

// The tool must be there: cmake/install-deps.sh installs it.
void RequireTool(const std::string& tool, const std::string& package) {
  ASSERT_EQ(Shell("command -v " + tool + " > /dev/null").status, 0)
      << tool << " is missing: install " << package << " (bash cmake/install-deps.sh)";
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The torque figure of the fixture run in every format, once for the whole file.
const fs::path& TorqueFigure() {
  static const fs::path stem = [] {
    const std::string dir = render_test::TempDir("vector");
    render_test::WriteFixtureRun(dir);
    const auto eval = ReadEvalCsv(dir + "/eval.csv");
    const fs::path s = fs::path(dir) / "torque";
    DrawTorque(eval, s.string(), "Motor torques: fixture, simulation", {6.0, 6.0, 6.0});
    return s;
  }();
  return stem;
}

fs::path With(const fs::path& stem, const char* ext) {
  return fs::path(stem).replace_extension(ext);
}

// How far two renderings of one page differ once the renderers' anti-aliasing and glyph hinting
// are averaged out: both shrunk 8:1 (a block of 8 × 8 pixels, 0.7 mm at 300 px/in).
struct Difference {
  double mean = 0;       ///< mean absolute difference of the blocks, 0–255
  double far_share = 0;  ///< share of blocks that differ by more than 48 in a channel
};
Difference Compare(const cv::Mat& a, const cv::Mat& b) {
  constexpr int kBlock = 8;
  cv::Mat sa, sb, diff;
  cv::resize(a, sa, a.size() / kBlock, 0, 0, cv::INTER_AREA);
  cv::resize(b, sb, b.size() / kBlock, 0, 0, cv::INTER_AREA);
  cv::absdiff(sa, sb, diff);
  cv::Mat c[3];
  cv::split(diff, c);
  const cv::Mat worst = cv::max(cv::max(c[0], c[1]), c[2]);  // the largest channel difference
  const cv::Scalar mean = cv::mean(diff);
  return {(mean[0] + mean[1] + mean[2]) / 3, cv::countNonZero(worst > 48) / double(worst.total())};
}

TEST(VectorOutput, TheSvgIsXmlWithItsTextAsText) {
  RequireTool("xmllint", "libxml2-utils");
  const fs::path svg = With(TorqueFigure(), ".svg");
  ASSERT_TRUE(fs::exists(svg));
  const Command lint = Shell("xmllint --noout '" + svg.string() + "' 2>&1");
  EXPECT_EQ(lint.status, 0) << lint.out;
  const std::string text = ReadFile(svg);
  EXPECT_NE(text.find("width=\"85.0"), std::string::npos);  // a journal column, in whole pixels
  EXPECT_GT(Count(text, "<text"), 20u);
  EXPECT_EQ(Count(text, "<path"), 0u);  // no glyph outlines
  EXPECT_NE(text.find(">time (s)</tspan>"), std::string::npos);
  EXPECT_NE(text.find("font-style=\"italic\">\u03C4</tspan>"), std::string::npos);  // τ₁ …
  EXPECT_NE(text.find("N\u00B7m"), std::string::npos);
}

TEST(VectorOutput, ThePdfsTextIsText) {
  RequireTool("pdftotext", "poppler-utils");
  const fs::path pdf = With(TorqueFigure(), ".pdf");
  ASSERT_TRUE(fs::exists(pdf));
  const Command text = Shell("pdftotext '" + pdf.string() + "' -");
  ASSERT_EQ(text.status, 0);
  for (const char* label : {"time (s)", "torque (N\u00B7m)", "Motor torques: fixture, simulation",
                            "hip", "stance", "limit \u00B16 N\u00B7m"}) {
    EXPECT_NE(text.out.find(label), std::string::npos) << label << " in:\n" << text.out;
  }
}

TEST(VectorOutput, ThePdfAndTheSvgRenderAsThePng) {
  RequireTool("pdftoppm", "poppler-utils");
  RequireTool("rsvg-convert", "librsvg2-bin");
  const fs::path stem = TorqueFigure();
  const cv::Mat png = cv::imread(With(stem, ".png").string());
  ASSERT_FALSE(png.empty());
  const PlotStyle style;
  const std::string dpi = std::to_string(static_cast<int>(style.dpi));
  const fs::path from_pdf = With(stem, ".pdf.png"), from_svg = With(stem, ".svg.png");
  ASSERT_EQ(Shell("pdftoppm -r " + dpi + " -png -singlefile '" + With(stem, ".pdf").string() +
                  "' '" + fs::path(from_pdf).replace_extension("").string() + "'")
                .status,
            0);
  ASSERT_EQ(
      Shell("rsvg-convert -w " + std::to_string(png.cols) + " -h " + std::to_string(png.rows) +
            " -b white '" + With(stem, ".svg").string() + "' -o '" + from_svg.string() + "'")
          .status,
      0);
  for (const fs::path& other : {from_pdf, from_svg}) {
    const cv::Mat img = cv::imread(other.string());
    ASSERT_FALSE(img.empty()) << other;
    ASSERT_EQ(img.size(), png.size()) << other << ": a page of another size";
    const Difference d = Compare(png, img);
    // Measured on the quick start's torque figure: PDF 1.2 and 0, SVG 0.4 and 0 (the text's
    // hinting and the lines' anti-aliasing); one axis title missing costs 0.001 (below).
    EXPECT_LT(d.mean, 2.5) << other;
    EXPECT_LT(d.far_share, 3e-4) << other;
    render_test::KeepForLook(other.string());
  }
  // The check can fail: the PNG with its x axis title painted over is far from itself.
  cv::Mat erased = png.clone();
  cv::rectangle(erased, cv::Rect(png.cols / 2 - 60, png.rows - 40, 120, 35),
                cv::Scalar(255, 255, 255), cv::FILLED);
  EXPECT_GT(Compare(png, erased).far_share, 6e-4);
}

TEST(VectorOutput, FormatPicksTheFiles) {
  const std::string dir = render_test::TempDir("formats");
  render_test::WriteFixtureRun(dir);
  const auto eval = ReadEvalCsv(dir + "/eval.csv");
  PlotStyle style;
  style.format = {"svg", "pdf"};
  DrawTorque(eval, dir + "/torque.png", "Motor torques", {}, style);
  EXPECT_FALSE(fs::exists(dir + "/torque.png"));
  EXPECT_TRUE(fs::exists(dir + "/torque.svg"));
  EXPECT_TRUE(fs::exists(dir + "/torque.pdf"));
}

}  // namespace
}  // namespace render
