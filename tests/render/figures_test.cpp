// The run-folder figures from a synthetic run folder (tests/render/fixture.h): each exists with the
// expected size and carries its data's colours; the video reads back with the expected frames; bad
// input names the file and the column. Set GAITLAB_RENDER_LOOK_DIR to keep the figures for a look.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "render/figure_common.h"
#include "render/run_figures.h"
#include "render/video.h"

#include "tests/render/fixture.h"

namespace render {
namespace {

// The fixture runs at 100 Hz, the experiments' default control rate.
constexpr double kPeriod_s = 0.01;

namespace fs = std::filesystem;

using render_test::KeepForLook;
using render_test::PngWidth;
using render_test::TempDir;

// Fraction of pixels within tol (per channel) of an RGB colour.
double ColourFraction(const cv::Mat& bgr, Rgb c, int tol = 40) {
  int n = 0;
  for (int r = 0; r < bgr.rows; ++r) {
    for (int col = 0; col < bgr.cols; ++col) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, col);
      if (std::abs(p[2] - c.r) <= tol && std::abs(p[1] - c.g) <= tol &&
          std::abs(p[0] - c.b) <= tol) {
        ++n;
      }
    }
  }
  return double(n) / (bgr.rows * bgr.cols);
}

double NonBackgroundFraction(const cv::Mat& bgr) {
  return 1.0 - ColourFraction(bgr, Rgb{255, 255, 255}, 3);
}

bool NoTemporaryFiles(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp") != std::string::npos) return false;
  }
  return true;
}

PlotStyle SmallVideoStyle() {
  PlotStyle s;
  s.video_width_px = 640;
  s.video_height_px = 360;
  return s;
}

TEST(RunFigures, DrawsEveryFigureOfARunFolder) {
  const std::string dir = TempDir("run");
  render_test::FixtureOptions o;
  o.ramp = true;
  o.cycles = 3;
  render_test::WriteFixtureRun(dir, o);
  RunFigureOptions options;
  options.style = SmallVideoStyle();
  options.video_every_n_steps = 3;  // fewer frames keep the test quick; 33.3 fps real time
  DrawRunFigures(dir, kPeriod_s, options);
  const PlotStyle& style = options.style;

  const fs::path figures = fs::path(dir) / "figures";
  for (const char* name : {"trajectory", "torque", "learning_curve"}) {
    for (const char* ext : {".png", ".svg", ".pdf"}) {
      const fs::path file = figures / (std::string(name) + ext);
      ASSERT_TRUE(fs::exists(file)) << file;
      KeepForLook(file.string());
    }
  }
  ASSERT_TRUE(fs::exists(figures / "rollout.mp4"));
  EXPECT_TRUE(NoTemporaryFiles(figures.string()));
  const int width_px = PngWidth(style.width_mm, style.dpi);

  // Torque: one column wide, the three motor colours, the three pairs' colours, both shades.
  const cv::Mat torque = cv::imread((figures / "torque.png").string());
  ASSERT_FALSE(torque.empty());
  EXPECT_EQ(torque.cols, width_px);
  EXPECT_GT(torque.rows, PngWidth(style.panel_height_mm, style.dpi) * 1.8);  // two panels
  for (int j = 0; j < 3; ++j) EXPECT_GT(ColourFraction(torque, style.palette[j]), 1e-3) << j;
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(ColourFraction(torque, detail::PairColour(style, k), 20), 1e-3) << k;
  }
  EXPECT_GT(ColourFraction(torque, style.stance_shade, 2), 0.05);
  EXPECT_GT(ColourFraction(torque, style.swing_shade, 2), 0.05);
  EXPECT_LT(ColourFraction(torque, style.palette[7], 20), 1e-4);  // no series beyond those

  // Trajectory: one column wide, gait grey, path blue, a sane amount of ink.
  const cv::Mat traj = cv::imread((figures / "trajectory.png").string());
  ASSERT_FALSE(traj.empty());
  EXPECT_EQ(traj.cols, width_px);
  EXPECT_GT(ColourFraction(traj, style.gait, 12), 1e-3);
  EXPECT_GT(ColourFraction(traj, style.palette[0]), 1e-3);
  const double ink = NonBackgroundFraction(traj);
  EXPECT_GT(ink, 0.03);
  EXPECT_LT(ink, 0.6);

  const cv::Mat learning = cv::imread((figures / "learning_curve.png").string());
  ASSERT_FALSE(learning.empty());
  EXPECT_EQ(learning.cols, width_px);
  EXPECT_GT(ColourFraction(learning, style.palette[0]), 1e-3);
  EXPECT_GT(ColourFraction(learning, style.palette[1]), 1e-4);  // greedy evaluations
  EXPECT_GT(ColourFraction(learning, style.palette[2]), 1e-4);  // epsilon
  EXPECT_GT(ColourFraction(learning, style.palette[3]), 1e-4);  // loss
  // Without the eval_rms_mm column there is no tracking panel: a shorter figure.
  render_test::FixtureOptions no_rms = o;
  no_rms.eval_rms = false;
  const std::string dir2 = TempDir("run_no_rms");
  render_test::WriteFixtureRun(dir2, no_rms);
  DrawLearningCurve(ReadTrainCsv(dir2 + "/train.csv"), 168, 20, dir2 + "/learning", style);
  const cv::Mat shorter = cv::imread(dir2 + "/learning.png");
  EXPECT_LT(shorter.rows + PngWidth(style.panel_height_mm * 0.5, style.dpi), learning.rows);

  // Video: every 3rd of the eval rows, at the frame size asked for, at real time.
  cv::VideoCapture video((figures / "rollout.mp4").string());
  ASSERT_TRUE(video.isOpened());
  const int rows = render_test::FixtureEvalRows(o);
  int frames = 0;
  cv::Mat frame;
  while (video.read(frame)) {
    if (frames == 0) {
      EXPECT_EQ(frame.cols, style.video_width_px);
      EXPECT_EQ(frame.rows, style.video_height_px);
    }
    ++frames;
  }
  EXPECT_EQ(frames, (rows + 2) / 3);
  EXPECT_NEAR(video.get(cv::CAP_PROP_FPS), 1.0 / (3 * render_test::kDt), 0.1);
}

// Fraction of an RgbImage's pixels within tol (per channel) of a colour.
double ColourFraction(const RgbImage& image, Rgb c, int tol) {
  int n = 0;
  for (std::size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    if (std::abs(image.rgb[i] - c.r) <= tol && std::abs(image.rgb[i + 1] - c.g) <= tol &&
        std::abs(image.rgb[i + 2] - c.b) <= tol) {
      ++n;
    }
  }
  return double(n) / (image.width_px * image.height_px);
}

// A frame for a live viewer (the Python module's render()): the video's size, in RGB order, the
// limb where the step put it.
TEST(RolloutFrame, IsTheVideosFrameInRgb) {
  const std::string dir = TempDir("frame");
  render_test::WriteFixtureRun(dir);
  const std::vector<EvalStep> eval = ReadEvalCsv(dir + "/eval.csv");
  const std::vector<GaitPoint> gait = ReadGaitCsv(dir + "/gait.csv");
  const PlotStyle style = SmallVideoStyle();
  const RgbImage first = DrawRolloutFrame(eval, gait, 0, style);
  EXPECT_EQ(first.width_px, style.video_width_px);
  EXPECT_EQ(first.height_px, style.video_height_px);
  ASSERT_EQ(first.rgb.size(), std::size_t(3) * first.width_px * first.height_px);
  // The target's orange ring is orange, not its channels swapped (blue).
  const Rgb orange = style.palette[1];
  EXPECT_GT(ColourFraction(first, orange, 20), 1e-4);
  EXPECT_LT(ColourFraction(first, Rgb{orange.b, orange.g, orange.r}, 20),
            ColourFraction(first, orange, 20) / 10);
  const RgbImage later = DrawRolloutFrame(eval, gait, eval.size() / 2, style);
  EXPECT_NE(first.rgb, later.rgb);
  EXPECT_THROW(DrawRolloutFrame(eval, gait, eval.size(), style), std::invalid_argument);
}

TEST(RunFigures, EvaluationOnlyRunSkipsTheLearningCurve) {
  const std::string dir = TempDir("eval_only");
  render_test::FixtureOptions o;
  o.train = false;
  render_test::WriteFixtureRun(dir, o);
  fs::remove(fs::path(dir) / "summary.json");
  RunFigureOptions options;
  options.video = false;
  DrawRunFigures(dir, kPeriod_s, options);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "figures" / "trajectory.png"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "figures" / "torque.png"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "figures" / "learning_curve.png"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "figures" / "rollout.mp4"));
}

TEST(RunFigures, NotConvergedRunStillDrawsItsLearningCurve) {
  const std::string dir = TempDir("not_converged");
  render_test::FixtureOptions o;
  o.converged = false;
  render_test::WriteFixtureRun(dir, o);
  RunFigureOptions options;
  options.video = false;
  options.learning_window = 5;
  DrawRunFigures(dir, kPeriod_s, options);
  const std::string path = (fs::path(dir) / "figures" / "learning_curve.png").string();
  ASSERT_TRUE(fs::exists(path));
  KeepForLook(path, "learning_curve_not_converged.png");
}

// Runs f and returns the message of the std::runtime_error it throws ("" if none).
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(RunFigures, MissingColumnNamesFileAndColumn) {
  const std::string dir = TempDir("bad_column");
  render_test::WriteFixtureRun(dir);
  // Rewrite eval.csv with tau2_nm renamed.
  const fs::path eval = fs::path(dir) / "eval.csv";
  std::ifstream in(eval);
  std::stringstream text;
  text << in.rdbuf();
  in.close();
  std::string s = text.str();
  s.replace(s.find("tau2_nm"), 7, "tau2_xx");
  std::ofstream(eval) << s;
  const std::string msg = ErrorOf([&] { DrawRunFigures(dir, kPeriod_s); });
  EXPECT_NE(msg.find("eval.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tau2_nm"), std::string::npos) << msg;
}

TEST(RunFigures, MissingFileIsNamed) {
  const std::string dir = TempDir("missing_file");
  render_test::WriteFixtureRun(dir);
  fs::remove(fs::path(dir) / "gait.csv");
  const std::string msg = ErrorOf([&] { DrawRunFigures(dir, kPeriod_s); });
  EXPECT_NE(msg.find("gait.csv"), std::string::npos) << msg;
}

TEST(RunFigures, MalformedNumberNamesColumn) {
  const std::string dir = TempDir("bad_number");
  render_test::WriteFixtureRun(dir);
  const fs::path train = fs::path(dir) / "train.csv";
  std::ifstream in(train);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  std::stringstream rest;
  rest << in.rdbuf();
  in.close();
  first.replace(0, first.find(','), "one");  // attempt = "one"
  std::ofstream(train) << header << "\n" << first << "\n" << rest.str();
  RunFigureOptions options;
  options.video = false;
  const std::string msg = ErrorOf([&] { DrawRunFigures(dir, kPeriod_s, options); });
  EXPECT_NE(msg.find("train.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'attempt'"), std::string::npos) << msg;
}

TEST(RunFigures, DpiSetsThePixelsNotTheLayout) {
  const std::string dir = TempDir("dpi");
  render_test::FixtureOptions o;
  o.cycles = 1;
  render_test::WriteFixtureRun(dir, o);
  const auto eval = ReadEvalCsv((fs::path(dir) / "eval.csv").string());
  PlotStyle style;
  style.format = {"png"};
  DrawTorque(eval, (fs::path(dir) / "torque_300").string(), "Motor torques", {}, style);
  style.dpi = 600;
  DrawTorque(eval, (fs::path(dir) / "torque_600").string(), "Motor torques", {}, style);
  KeepForLook((fs::path(dir) / "torque_600.png").string());
  const cv::Mat a = cv::imread((fs::path(dir) / "torque_300.png").string());
  const cv::Mat b = cv::imread((fs::path(dir) / "torque_600.png").string());
  EXPECT_EQ(b.cols, 2 * a.cols);
  EXPECT_NEAR(b.rows, 2 * a.rows, 1);
  EXPECT_FALSE(fs::exists(fs::path(dir) / "torque_600.svg"));  // render.format: png only
  for (int j = 0; j < 3; ++j) EXPECT_GT(ColourFraction(b, style.palette[j]), 1e-3) << j;
}

// At two columns the trajectory's W and G panels share a row: the figure is wider than tall.
TEST(RunFigures, TwoColumnsLayPanelsSideBySide) {
  const std::string dir = TempDir("two_columns");
  render_test::FixtureOptions o;
  o.cycles = 3;
  render_test::WriteFixtureRun(dir, o);
  const auto eval = ReadEvalCsv((fs::path(dir) / "eval.csv").string());
  const auto gait = ReadGaitCsv((fs::path(dir) / "gait.csv").string());
  PlotStyle style;
  style.format = {"png"};
  style.width_mm = 180;
  DrawTrajectory(eval, gait, (fs::path(dir) / "trajectory_180").string(), style);
  style.width_mm = 85;
  DrawTrajectory(eval, gait, (fs::path(dir) / "trajectory_85").string(), style);
  KeepForLook((fs::path(dir) / "trajectory_180.png").string());
  const cv::Mat wide = cv::imread((fs::path(dir) / "trajectory_180.png").string());
  const cv::Mat narrow = cv::imread((fs::path(dir) / "trajectory_85.png").string());
  EXPECT_EQ(wide.cols, PngWidth(180, style.dpi));
  EXPECT_GT(wide.cols, wide.rows);
  EXPECT_LT(narrow.cols, narrow.rows);
}

TEST(TorqueAxis, FitsTheDataAndShowsALimitJustBeyondIt) {
  std::vector<EvalStep> eval(2);
  eval[0].tau_nm = {5.0, -2.0, 1.0};
  eval[1].tau_nm = {-4.0, 3.0, 0.5};
  const std::array<double, 3> none{kNaN, kNaN, kNaN};
  const auto fitted = detail::FitTorqueAxis({&eval}, none);
  EXPECT_FALSE(fitted.limits_shown);
  EXPECT_LT(fitted.lo, -4.0);
  EXPECT_GT(fitted.lo, -5.0);  // fitted, not rounded out to −10
  EXPECT_GT(fitted.hi, 5.0);
  EXPECT_LT(fitted.hi, 6.0);
  const auto near = detail::FitTorqueAxis({&eval}, {6.0, 6.0, 6.0});
  EXPECT_TRUE(near.limits_shown);
  EXPECT_LT(near.lo, -6.0);
  EXPECT_GT(near.hi, 6.0);
  const auto far = detail::FitTorqueAxis({&eval}, {18.0, 18.0, 18.0});
  EXPECT_FALSE(far.limits_shown);
  EXPECT_LT(far.hi, 6.0);
  EXPECT_EQ(detail::LimitText({18.0, 18.0, 18.0}), "limit \u00B118 N\u00B7m");
  EXPECT_EQ(detail::LimitText({18.0, 18.0, 9.0}), "limits \u00B118, 18, 9 N\u00B7m");
  EXPECT_EQ(detail::LimitText(none), "");
  // |τ1| − |τ2| of the two steps.
  const auto d = detail::TorqueDifference(eval, {0, 1});
  EXPECT_DOUBLE_EQ(d[0], 3.0);
  EXPECT_DOUBLE_EQ(d[1], 1.0);
}

TEST(RunFigures, OptionsAreChecked) {
  const std::string dir = TempDir("bad_options");
  render_test::WriteFixtureRun(dir);
  RunFigureOptions o;
  o.video_every_n_steps = 0;
  EXPECT_THROW(DrawRunFigures(dir, kPeriod_s, o), base::InvalidField);
  o = {};
  o.learning_window = 0;
  try {
    DrawRunFigures(dir, kPeriod_s, o);
    FAIL();
  } catch (const base::InvalidField& e) {
    EXPECT_EQ(e.key(), "render.learning_window");
  }
}

// Item 12 of #24: in-range sizes that leave a panel too small for its text are found by the check
// on a stand-in run (no files) exactly when drawing a run's figures fails on them, so a run can be
// refused before it trains. Tried beyond the case: each size key alone at its extreme, and
// pairs of them.
TEST(RunFigures, TheLayoutCheckFailsExactlyWhenTheFiguresWould) {
  const std::string dir = TempDir("layout_check");
  render_test::WriteFixtureRun(dir);
  struct Sizes {
    double width_mm, panel_height_mm, font_pt, label_pt, title_pt, padding_pt;
  };
  const PlotStyle d;
  const Sizes cases[] = {
      {d.width_mm, d.panel_height_mm, d.font_size_pt, d.label_font_size_pt, d.title_font_size_pt,
       d.padding_pt},
      {40, 15, 4, 4, 4, 0},        // everything small: fits
      {400, 300, 24, 24, 30, 30},  // everything large: fits
      {40, d.panel_height_mm, 24, d.label_font_size_pt, d.title_font_size_pt, d.padding_pt},
      {d.width_mm, 15, d.font_size_pt, 24, d.title_font_size_pt, d.padding_pt},
      {40, d.panel_height_mm, d.font_size_pt, d.label_font_size_pt, d.title_font_size_pt, 30},
      {d.width_mm, 15, 24, 24, 30, d.padding_pt},
      {40, 15, d.font_size_pt, d.label_font_size_pt, d.title_font_size_pt, d.padding_pt},
      {d.width_mm, d.panel_height_mm, 24, 24, 30, 30},
      {40, 300, 24, 24, 30, 3},
  };
  int refused = 0;
  for (const Sizes& c : cases) {
    RunFigureOptions o;
    o.video = false;
    o.style.format = {"svg"};
    o.style.width_mm = c.width_mm;
    o.style.panel_height_mm = c.panel_height_mm;
    o.style.font_size_pt = c.font_pt;
    o.style.label_font_size_pt = c.label_pt;
    o.style.title_font_size_pt = c.title_pt;
    o.style.padding_pt = c.padding_pt;
    SCOPED_TRACE(std::to_string(c.width_mm) + " x " + std::to_string(c.panel_height_mm) +
                 " mm, fonts " + std::to_string(c.font_pt) + "/" + std::to_string(c.label_pt) +
                 "/" + std::to_string(c.title_pt) + " pt, padding " + std::to_string(c.padding_pt));
    bool check_refused = false, drawing_failed = false;
    try {
      CheckRunFigureLayout(o);
    } catch (const PanelTooSmall& e) {
      check_refused = true;
      EXPECT_NE(std::string(e.what()).find(" figure: render: a panel of"), std::string::npos)
          << e.what();
    }
    try {
      DrawRunFigures(dir, kPeriod_s, o);
    } catch (const PanelTooSmall&) {
      drawing_failed = true;
    }
    EXPECT_EQ(check_refused, drawing_failed);
    refused += check_refused;
  }
  EXPECT_GE(refused, 3);  // the cases do reach the failure
  EXPECT_LE(refused, 7);
}

}  // namespace
}  // namespace render
