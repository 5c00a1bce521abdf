#include "calib/calibration_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::string error_of(const std::string& text) {
  return testing::thrown_message([&] { parse_calibration_entries(text, "c.yaml"); });
}

// Matrices of every size and element type a file may hold, values across double's range: what
// OpenCV's own writer makes of them (long data wrapped over several lines, JSON as well as YAML)
// our reader reads back exactly as OpenCV's own reader does.
TEST(CalibrationFile, ReadsWhatOpenCVWritesAsOpenCVReadsIt) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> mantissa(-1, 1);
  std::uniform_int_distribution<int> exponent(-300, 300), side(1, 8);
  for (const char* format : {".yaml", ".json"}) {
    cv::FileStorage out(format, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    std::vector<std::pair<std::string, cv::Mat>> written;
    for (int k = 0; k < 12; ++k) {
      const int type = k % 3 == 0 ? CV_64F : k % 3 == 1 ? CV_32F : CV_32S;
      cv::Mat m(side(random), side(random), CV_64F);
      for (double& v : cv::Mat_<double>(m)) v = std::ldexp(mantissa(random), exponent(random));
      if (type == CV_32F) m = m / 1e290;  // into float's range
      if (type == CV_32S) m = m * 0;
      m.convertTo(m, type);
      written.emplace_back("M" + std::to_string(k), m);
      out << written.back().first << m;
    }
    out << "image_width" << 640 << "ratio" << 2.0000000000000004 << "when"
        << "yesterday";
    const std::string text = out.releaseAndGetString();
    const CalibrationEntries entries = parse_calibration_entries(text, "c");
    cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    for (const auto& [name, m] : written) {
      cv::Mat theirs;
      in[name] >> theirs;
      theirs.convertTo(theirs, CV_64F);
      const FileMatrix& ours = entries.matrices.at(name);
      ASSERT_EQ(ours.rows, theirs.rows) << format << " " << name;
      ASSERT_EQ(ours.cols, theirs.cols) << format << " " << name;
      for (int i = 0; i < theirs.rows * theirs.cols; ++i) {
        EXPECT_EQ(ours.data[i], theirs.at<double>(i)) << format << " " << name << " " << i;
      }
    }
    EXPECT_EQ(entries.numbers.at("image_width"), 640);
    EXPECT_EQ(entries.numbers.at("ratio"), static_cast<double>(in["ratio"]));
    EXPECT_EQ(entries.texts.at("when"), "yesterday");
  }
}

TEST(CalibrationFile, ReadsTheYamlPeopleWrite) {
  // No %YAML line, comments, CRLF line ends, the data on lines of its own, '...' at the end.
  const CalibrationEntries e = parse_calibration_entries(
      "# rig of 2026-12-01\r\nratio: 2.5   # L-R over L-M\r\nK: !!opencv-matrix\r\n  rows: 1\r\n"
      "  cols: 3\r\n  dt: d\r\n  data: [\r\n     1., -.Inf,\r\n     .Nan ]\r\nnote: \"a # b\"\r\n"
      "points:\r\n  - [1, 2]\r\nbig: 1e400\r\ntiny: -1e-400\r\n...\r\n",
      "c.yaml");
  EXPECT_EQ(e.numbers.at("ratio"), 2.5);
  const FileMatrix& k = e.matrices.at("K");
  ASSERT_EQ(k.data.size(), 3u);
  EXPECT_EQ(k.data[0], 1.0);
  EXPECT_EQ(k.data[1], -INFINITY);
  EXPECT_TRUE(std::isnan(k.data[2]));
  EXPECT_EQ(e.others.at("points"), "a nested map or sequence");
  EXPECT_EQ(e.texts.count("note"), 0u);  // not a plain word: kept as other
  EXPECT_EQ(e.origins.at("K"), "c.yaml:3");
  EXPECT_EQ(e.numbers.at("big"), INFINITY);  // beyond double: infinite, then refused as such
  EXPECT_EQ(e.numbers.at("tiny"), 0.0);
}

TEST(CalibrationFile, MalformedFilesAreErrorsNamingFileLineAndWhatWasExpected) {
  const std::string m = "K: !!opencv-matrix\n  rows: 1\n  cols: 2\n  dt: d\n";
  const std::pair<std::string, std::string> cases[] = {
      {"", "c.yaml: holds no entries"},
      {"%YAML:1.0\n---\n", "c.yaml: holds no entries"},
      {"<?xml version=\"1.0\"?>\n<opencv_storage/>", "an XML calibration"},
      {"{\"K\": {\"type_id\": \"opencv-matrix\", \"rows\": 1}}", "'K' has no 'cols'"},
      {"{\"a\": }", "c.yaml: not valid JSON"},
      {"a: 1\na: 2\n", "c.yaml:2: 'a' is given twice (first at c.yaml:1)"},
      {"a: 1\n  b: 2\n", "c.yaml:2: an indented line under 'a', which is a number"},
      {"  b: 2\n", "c.yaml:1: an indented line before any entry"},
      {"\tb: 2\n", "c.yaml:1: a tab in the indentation"},
      {"a b: 1\n", "c.yaml:1: 'a b: 1'; expected 'name: value'"},
      {"a:1\n", "c.yaml:1: 'a:1'; expected 'name: value'"},
      {"%TAG ! x\na: 1\n", "c.yaml:1: '%TAG ! x'; the only directive read is %YAML:1.0"},
      {"a: 1\n%YAML:1.0\n", "c.yaml:2: a %YAML directive after the file's start"},
      {"a: 1\n---\nb: 2\n", "c.yaml:2: a second YAML document"},
      {"a: 1\n...\nb: 2\n", "c.yaml:3: text after the end of the document"},
      {m + "  data: [ 1., 2. ]\n  data: [ 1. ]\n", "c.yaml:6: 'K' gives 'data' twice"},
      {m + "  data: [ 1., x ]\n", "c.yaml:5: 'x' in the data of 'K' is not a number"},
      {m + "  data: [ 1., , 2. ]\n", "c.yaml:5: '' in the data of 'K' is not a number"},
      {m + "  data: [ 1. 2. ]\n", "c.yaml:5: '1. 2.' in the data of 'K' is not a number"},
      {m + "  data: [ 1., 2. ] 3.\n", "c.yaml:5: '3.' after the ']' of 'K'"},
      {m + "  data: [ 1., 2.\nb: 1\n", "c.yaml:6: the data of 'K' (c.yaml:1) is not closed"},
      {m + "  data: [ 1., 2.\n",
       "c.yaml: the data of 'K' (c.yaml:1) is not closed with ']' "
       "before the end of the file"},
      {m + "  data: 1.\n", "c.yaml:5: 'K''s data is '1.'; expected '[ v, v, ... ]'"},
      {m + "  data: [ 1., 2., 3. ]\n", "c.yaml:1: 'K' is 1x2 with 3 values"},
      {m + "  depth: 3\n", "c.yaml:5: 'K' has 'depth: 3'; an opencv-matrix holds rows, cols"},
      {"K: !!opencv-matrix\n  rows: 1\n  dt: d\n  data: [ 1. ]\n", "c.yaml:1: 'K' has no 'cols'"},
      {"K: !!opencv-matrix\n  rows: x\n", "c.yaml:2: 'K''s rows is 'x'; expected a whole number"},
      {"K: !!opencv-matrix\n  rows: 1\n  cols: 1\n  dt: 3d\n",
       "c.yaml:4: 'K' has dt '3d'; expected one channel"},
      {"K: !!opencv-matrix\n  rows: 100000000\n  cols: 3\n  dt: d\n  data: [ 1. ]\n",
       "c.yaml:1: 'K' is 100000000x3 with 1 values; expected at most 64 entries"},
      {"K: !!opencv-matrix\n  rows: 9223372036854775807\n  cols: 9223372036854775807\n  dt: d\n"
       "  data: [ 1. ]\n",
       "is 9223372036854775807x9223372036854775807 with 1 values"},
  };
  for (const auto& [text, words] : cases) {
    const std::string what = error_of(text);
    EXPECT_NE(what.find(words), std::string::npos) << words << "\n  got: " << what;
  }
  // More values than any matrix of a calibration: refused while reading, not after.
  std::string many = m + "  data: [ ";
  for (int i = 0; i < 100000; ++i) many += "1., ";
  EXPECT_NE(error_of(many + "1. ]\n").find("c.yaml:5: 'K' has more than 64 values"),
            std::string::npos);
}

// The 36 bytes on which OpenCV 4.6's FileStorage YAML parser never returns (found by fuzz.sh):
// ours refuses them (a hang here would be CTest's timeout).
TEST(CalibrationFile, TheFileThatHungOpenCVsParserIsRefused) {
  const std::string what = error_of("   s :iAML:1.\n-.\n-   :.%YAM");
  EXPECT_NE(what.find("c.yaml:1: an indented line before any entry"), std::string::npos) << what;
}

}  // namespace
}  // namespace tristereo
