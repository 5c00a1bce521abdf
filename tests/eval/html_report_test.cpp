#include "eval/html_report.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <string>

namespace tristereo {
namespace {

// RFC 4648 base64 by a table of its own: the embedded images decode to the pixels put in.
std::vector<uint8_t> decode_base64(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<uint8_t> out;
  uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) break;  // '=' padding
    bits = (bits << 6) | static_cast<uint32_t>(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<uint8_t>((bits >> count) & 0xFF));
    }
  }
  return out;
}

cv::Mat image(int seed) {  // the same pixels for the same seed
  cv::Mat m(20, 30, CV_8UC3);
  cv::RNG rng(static_cast<uint64_t>(seed) + 1);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

DisparityMetrics metrics(double epe) {
  DisparityMetrics m;
  m.epe = epe;
  m.d1 = 2 * epe;
  m.pixels = 600;
  return m;
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(HtmlReport, EmbedsEveryViewRanksTheWorstFirstAndEscapesNames) {
  std::vector<ReportImage> images;
  for (int i = 0; i < 3; ++i) {
    ReportImage im{"img<" + std::to_string(i) + ">", image(i), {}};
    for (const char* method : {"net", "tri_sgm"}) {
      im.methods.push_back({method, image(10 + i), image(20 + i), metrics(1.0 + (i == 1) * 5)});
    }
    images.push_back(std::move(im));
  }
  SparsificationCurve curve;
  curve.fractions = {0.5, 1.0};
  curve.epe = {0.5, 1.5};
  curve.oracle = {0.2, 1.5};
  const std::string page =
      html_report({{"net", metrics(1.5), curve}, {"tri_sgm", metrics(2.5), {}}}, images);
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(count(page, "<img "), 3u * (1 + 2 * 2));  // the Left view, two maps per method
  EXPECT_EQ(count(page, "<tr class=\"method\">"), 2u);
  EXPECT_EQ(count(page, "<svg"), 1u);  // only the method with a confidence has a curve
  EXPECT_NE(page.find("<td>1.500</td><td>3.00</td>"), std::string::npos);  // net's mean row
  // The worst image (EPE 6) first; ids escaped, never raw markup.
  EXPECT_LT(page.find("img&lt;1&gt;"), page.find("img&lt;0&gt;"));
  EXPECT_EQ(page.find("img<1>"), std::string::npos);
  // Each embedded image decodes to the pixels it was given (RGB shown, PNG stores BGR).
  const std::regex uri("data:image/png;base64,([A-Za-z0-9+/=]+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(page, m, uri));
  const cv::Mat decoded = cv::imdecode(decode_base64(m[1].str()), cv::IMREAD_COLOR);
  cv::Mat rgb;
  cv::cvtColor(decoded, rgb, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(rgb, image(1), cv::NORM_INF), 0);  // the worst image's Left view
}

TEST(HtmlReport, ImagesWiderThanTheLimitAreShownSmaller) {
  const cv::Mat wide(10, 1000, CV_32FC3, cv::Scalar::all(0.5));
  const std::string uri = png_data_uri(wide, 250);
  const cv::Mat decoded =
      cv::imdecode(decode_base64(uri.substr(uri.find(',') + 1)), cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.cols, 250);
  EXPECT_EQ(decoded.rows, 2);
  EXPECT_EQ(decoded.at<cv::Vec3b>(0, 0)[0], 128);  // 0.5 of 255, rounded
}

}  // namespace
}  // namespace tristereo
