// gaitlab compare's table says what it means: the interval it prints, no ± for one run, and a
// warning when the compared runs differ in other keys.

#include "app/lab/compare.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace app::lab {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A run folder with the two files compare reads.
fs::path FakeRun(const fs::path& root, const std::string& name, int seed, double mass_kg,
                 int max_attempts, double rms_mm) {
  const fs::path dir = root / name;
  WriteText(dir / "summary.json",
            "{\"completion_rate\": 1.0, \"tracking_rms_mm\": " + std::to_string(rms_mm) + "}\n");
  WriteText(dir / "config.yaml", "name: fake\nseed: " + std::to_string(seed) +
                                     "\nload:\n  mass_kg: " + std::to_string(mass_kg) +
                                     "\ntrain:\n  max_attempts: " + std::to_string(max_attempts) +
                                     "\n  gait_stride_scale: [1, 1]\nrender:\n  dpi: " +
                                     std::to_string(100 + seed) + "\n");
  return dir;
}

// Runs WriteComparison with stderr captured.
std::string Compare(const std::vector<fs::path>& dirs, const CompareSpec& spec,
                    const fs::path& out) {
  std::ostringstream err;
  std::streambuf* old = std::cerr.rdbuf(err.rdbuf());
  std::ostringstream out_text;
  std::streambuf* old_out = std::cout.rdbuf(out_text.rdbuf());
  WriteComparison(ReadRuns(dirs, spec), spec, out, /*no_figures=*/true);
  std::cerr.rdbuf(old);
  std::cout.rdbuf(old_out);
  return err.str();
}

TEST(CompareTest, OneRunHasNoIntervalAndSeveralHaveTheirMeansInterval) {
  EXPECT_EQ(MeanIntervalCell({0.5}), "0.500 (1)");
  EXPECT_EQ(MeanIntervalCell({}), "n/a");
  // Two values 1 and 3: mean 2, s = √2, half-width t(0.975, 1) · s / √2 = 12.706.
  EXPECT_EQ(MeanIntervalCell({1.0, 3.0}), "2.000 ± 12.706 (2)");
  EXPECT_EQ(MeanIntervalCell({1.0, 3.0, std::nan("")}), "2.000 ± 12.706 (2)");
}

TEST(CompareTest, RunsThatDifferInAnotherKeyAreWarnedAbout) {
  const fs::path root = fs::temp_directory_path() / "gaitlab_compare_warning";
  fs::remove_all(root);
  // Load 3 and 7 kg, but one of the 7 kg runs trained for 100 attempts instead of 300.
  const std::vector<fs::path> dirs = {
      FakeRun(root, "a", 1, 3, 300, 0.5), FakeRun(root, "b", 2, 3, 300, 0.7),
      FakeRun(root, "c", 1, 7, 300, 0.9), FakeRun(root, "d", 2, 7, 100, 1.9)};
  CompareSpec spec;
  spec.metrics = {"tracking_rms_mm"};
  spec.by = {"load.mass_kg"};
  const std::vector<KeyDifference> differences = DifferingKeys(ReadRuns(dirs, spec), spec);
  // seed (the runs of a group), the compared key and render.* are not differences.
  ASSERT_EQ(differences.size(), 1u);
  EXPECT_EQ(differences[0].key, "train.max_attempts");

  const std::string err = Compare(dirs, spec, root / "cmp");
  const std::string expected_line = "  train.max_attempts: 300 (" + dirs[0].string() + ", " +
                                    dirs[1].string() + ", " + dirs[2].string() + "), 100 (" +
                                    dirs[3].string() + ")\n";
  EXPECT_EQ(err,
            "warning: the compared runs differ in 1 key besides the compared ones, so their "
            "difference is not the compared keys' alone:\n" +
                expected_line);
  const std::string md = Slurp(root / "cmp/table.md");
  EXPECT_NE(md.find("**Warning:** the compared runs differ in 1 key"), std::string::npos) << md;
  EXPECT_NE(md.find("- `train.max_attempts`: 300 ("), std::string::npos) << md;
  // The interval is named; two runs per group give mean ± half-width (n).
  EXPECT_NE(md.find("95 % confidence interval of that mean"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.600 ± 1.271 (2) |"), std::string::npos) << md;  // 0.5 and 0.7
  EXPECT_EQ(md.find("± 0.000"), std::string::npos) << md;

  // The same runs compared against max_attempts: nothing else differs, nothing is warned; each
  // cell now holds one run, with no ±.
  spec.against = "train.max_attempts";
  EXPECT_EQ(Compare(dirs, spec, root / "cmp2"), "");
  const std::string md2 = Slurp(root / "cmp2/table.md");
  EXPECT_EQ(md2.find("Warning"), std::string::npos) << md2;
  EXPECT_NE(md2.find("| 1.900 (1) |"), std::string::npos) << md2;
  fs::remove_all(root);
}

// The tails' statistics on hand-computed cases (issue 23's report: worst seed, IQM with a
// stratified-bootstrap interval, optimality gap).
TEST(CompareTest, InterquartileMeanCutsAQuarterOffEachEnd) {
  // 8 values: 2 cut off each end, the mean of 3, 4, 5, 6.
  EXPECT_DOUBLE_EQ(InterquartileMean({8, 1, 7, 2, 6, 3, 5, 4}), 4.5);
  // 5 values: 1 cut off each end; the outliers do not count.
  EXPECT_DOUBLE_EQ(InterquartileMean({0.0, 1.0, 1.0, 1.0, 100.0}), 1.0);
  // Fewer than 4: nothing is cut. NaN is skipped.
  EXPECT_DOUBLE_EQ(InterquartileMean({0.2, 0.4, std::nan("")}), 0.3);
  EXPECT_TRUE(std::isnan(InterquartileMean({})));
}

TEST(CompareTest, OptimalityGapIsTheMeanShortfall) {
  // (0 + 0.05 + 0.45) / 3: the run above the bar does not make up for the others.
  EXPECT_NEAR(OptimalityGap({1.0, 0.9, 0.5}, 0.95), 0.5 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(OptimalityGap({0.96, 1.0}, 0.95), 0.0);
}

TEST(CompareTest, TheBootstrapResamplesWithinEachStratum) {
  // Two conditions, one all 0 and one all 1: every stratified resample pools four 0s and four 1s,
  // whose IQM is 0.5, so the interval is the point 0.5.
  const Interval stratified = IqmBootstrapInterval({{0, 0, 0, 0}, {1, 1, 1, 1}}, 2000, 7);
  EXPECT_DOUBLE_EQ(stratified.lo, 0.5);
  EXPECT_DOUBLE_EQ(stratified.hi, 0.5);
  // The same eight values as one stratum: resamples draw more 0s or more 1s, the interval opens.
  const Interval pooled = IqmBootstrapInterval({{0, 0, 0, 0, 1, 1, 1, 1}}, 2000, 7);
  EXPECT_LT(pooled.lo, 0.5);
  EXPECT_GT(pooled.hi, 0.5);
  EXPECT_GE(pooled.lo, 0.0);
  EXPECT_LE(pooled.hi, 1.0);
  // Constant values: the point; the same seed: the same interval.
  const Interval constant = IqmBootstrapInterval({{0.9, 0.9, 0.9}}, 100, 1);
  EXPECT_DOUBLE_EQ(constant.lo, 0.9);
  EXPECT_DOUBLE_EQ(constant.hi, 0.9);
  const Interval again = IqmBootstrapInterval({{0, 0, 0, 0, 1, 1, 1, 1}}, 2000, 7);
  EXPECT_EQ(again.lo, pooled.lo);
  EXPECT_EQ(again.hi, pooled.hi);
}

TEST(CompareTest, TailsTableShowsEveryRunAndTheWorst) {
  const fs::path root = fs::temp_directory_path() / "gaitlab_compare_tails";
  fs::remove_all(root);
  std::vector<fs::path> dirs;
  const double nominal[] = {1.0, 0.9, 0.5};
  const double lighter[] = {0.0, 1.0, 1.0};
  for (int i = 0; i < 3; ++i) {
    const fs::path dir = root / ("seed=" + std::to_string(101 + i));
    WriteText(dir / "summary.json",
              "{\"completion_rate\": " + std::to_string(nominal[i]) +
                  ", \"tracking_rms_mm\": 0.5, \"suite\": {\"lighter\": {\"completion_rate\": " +
                  std::to_string(lighter[i]) + "}}}\n");
    WriteText(dir / "config.yaml", "name: fake\nseed: " + std::to_string(101 + i) + "\n");
    dirs.push_back(dir);
  }
  CompareSpec spec;
  spec.metrics = {"completion_rate", "tracking_rms_mm", "suite.lighter.completion_rate"};
  Compare(dirs, spec, root / "cmp");
  const std::string md = Slurp(root / "cmp/tails.md");
  // Only the completion metrics, each run by its seed, the worst of each, and the gap:
  // (0 + 0.05 + 0.45) / 3 and (0.95 + 0 + 0) / 3.
  EXPECT_NE(md.find("| seed | completion_rate | suite.lighter |"), std::string::npos) << md;
  EXPECT_EQ(md.find("tracking_rms_mm"), std::string::npos) << md;
  EXPECT_NE(md.find("| 102 | 0.900 | 1.000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| **worst** | **0.500** | **0.000** |"), std::string::npos) << md;
  EXPECT_NE(md.find("| gap to 0.95 | 0.167 | 0.317 |"), std::string::npos) << md;
  // Pooled: six values, the worst 0.
  EXPECT_NE(md.find("All 2 metrics pooled (6 run × metric values, stratified by metric): worst "
                    "**0.000**"),
            std::string::npos)
      << md;
  const std::string csv = Slurp(root / "cmp/tails.csv");
  EXPECT_NE(csv.find("all runs,,suite.lighter.completion_rate,3,0,"), std::string::npos) << csv;
  fs::remove_all(root);
}

}  // namespace
}  // namespace app::lab
