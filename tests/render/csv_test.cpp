// The run-folder CSV reader: columns by header name, nan tolerated, errors name file, row and
// column.

#include "render/csv.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "render/plot_style.h"

namespace render {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, ReadsColumnsByNameInAnyOrder) {
  const CsvReader t = CsvReader::Parse("b,a,phase\n1.5,2,swing\n-3e-2,4,stance\n", "mem.csv");
  EXPECT_EQ(t.num_rows(), 2);
  const auto a = t.MapRows([](const CsvReader::Row& r) { return r.Number("a"); });
  const auto b = t.MapRows([](const CsvReader::Row& r) { return r.Number("b"); });
  EXPECT_DOUBLE_EQ(a[0], 2);
  EXPECT_DOUBLE_EQ(a[1], 4);
  EXPECT_DOUBLE_EQ(b[1], -0.03);
  EXPECT_EQ(t.MapRows([](const CsvReader::Row& r) { return r.Text("phase"); })[1], "stance");
}

TEST(Csv, NanAndEmptyFieldsAreNaN) {
  const CsvReader t = CsvReader::Parse("x,y\nnan,1\n,2\n-nan,3\r\n", "mem.csv");
  const auto x = t.MapRows([](const CsvReader::Row& r) { return r.Number("x"); });
  ASSERT_EQ(x.size(), 3u);
  for (double v : x) EXPECT_TRUE(std::isnan(v));
  // CRLF line ends too.
  EXPECT_DOUBLE_EQ(t.MapRows([](const CsvReader::Row& r) { return r.Number("y"); })[2], 3);
}

TEST(Csv, MissingColumnNamesFileAndColumn) {
  const CsvReader t = CsvReader::Parse("x,y\n1,2\n", "runs/a/eval.csv");
  const std::string msg =
      ErrorOf([&] { t.MapRows([](const CsvReader::Row& r) { return r.Number("tau1_nm"); }); });
  EXPECT_NE(msg.find("runs/a/eval.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tau1_nm"), std::string::npos) << msg;
}

TEST(Csv, BadNumberNamesRowAndColumn) {
  const CsvReader t = CsvReader::Parse("x,y\n1,2\n3,oops\n", "f.csv");
  const std::string msg =
      ErrorOf([&] { t.MapRows([](const CsvReader::Row& r) { return r.Number("y"); }); });
  EXPECT_NE(msg.find("f.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("row 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'y'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("oops"), std::string::npos) << msg;
}

TEST(Csv, RaggedRowAndMissingFileAreErrors) {
  EXPECT_NE(ErrorOf([] { CsvReader::Parse("x,y\n1,2,3\n", "f.csv"); }).find("f.csv:2"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { CsvReader::Read("/nonexistent/train.csv"); }).find("train.csv"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { CsvReader::Parse("", "empty.csv"); }).find("empty.csv"),
            std::string::npos);
}

TEST(Csv, WrittenTablesReadBack) {
  const std::string path = ::testing::TempDir() + "/csv_test_roundtrip.csv";
  CsvWriter w({"step", "x_m", "phase"});
  w.Row().Add(1).Add(0.125).Add("swing");
  w.Row().Add(2).Add(std::numeric_limits<double>::quiet_NaN()).Add("stance");
  w.Write(path);
  const CsvReader r = CsvReader::Read(path);
  EXPECT_EQ(r.num_rows(), 2);
  const auto x = r.MapRows([](const CsvReader::Row& row) { return row.Number("x_m"); });
  EXPECT_EQ(x[0], 0.125);
  EXPECT_TRUE(std::isnan(x[1]));
  EXPECT_EQ(r.MapRows([](const CsvReader::Row& row) { return row.Text("phase"); })[1], "stance");
  std::remove(path.c_str());
}

TEST(PlotStyle, CheckNamesTheKey) {
  PlotStyle s;
  EXPECT_NO_THROW(base::Check(s, "render"));
  s.dpi = 10;
  EXPECT_NE(ErrorOf([&] { base::Check(s, "render"); }).find("render.dpi"), std::string::npos);
  s = {};
  s.format = {"png", "jpg"};
  EXPECT_NE(ErrorOf([&] { base::Check(s, "render"); }).find("render.format"), std::string::npos);
}

}  // namespace
}  // namespace render
