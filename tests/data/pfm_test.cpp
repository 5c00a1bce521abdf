#include "data/pfm.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "core/file_util.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::string big_endian_float(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  std::string s(4, '\0');
  for (int k = 0; k < 4; ++k) s[k] = static_cast<char>((bits >> (24 - 8 * k)) & 0xFF);
  return s;
}

TEST(Pfm, ReadsHandWrittenBigEndianBottomUpRows) {
  // 2 x 2 grey, scale +1 (big-endian); the first stored row is the bottom one.
  std::string bytes = "Pf\n2 2\n1.0\n";
  for (float v : {3.f, 4.f, 1.f, 2.f}) bytes += big_endian_float(v);
  const cv::Mat m = parse_pfm(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "t");
  ASSERT_EQ(m.type(), CV_32FC1);
  EXPECT_EQ(m.at<float>(0, 0), 1.f);
  EXPECT_EQ(m.at<float>(0, 1), 2.f);
  EXPECT_EQ(m.at<float>(1, 0), 3.f);
  EXPECT_EQ(m.at<float>(1, 1), 4.f);
}

TEST(Pfm, RoundTripsBothByteOrdersAndChannelCounts) {
  testing::TempDir dir;
  cv::Mat grey(5, 7, CV_32FC1), colour(3, 4, CV_32FC3);
  cv::randu(grey, -100, 100);
  cv::randu(colour, 0, 1);
  grey.at<float>(2, 3) = std::numeric_limits<float>::infinity();
  for (bool big : {false, true}) {
    write_pfm(dir.file("g.pfm"), grey, big);
    write_pfm(dir.file("c.pfm"), colour, big);
    const cv::Mat g = read_pfm(dir.file("g.pfm")), c = read_pfm(dir.file("c.pfm"));
    EXPECT_EQ(cv::norm(g != grey, cv::NORM_L1), 0) << "big-endian " << big;
    ASSERT_EQ(c.type(), CV_32FC3);
    EXPECT_EQ(cv::norm(c, colour, cv::NORM_INF), 0) << "big-endian " << big;
  }
}

TEST(Pfm, MalformedFilesAreClearErrors) {
  auto error_of = [](const std::string& bytes) {
    try {
      parse_pfm(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "bad.pfm");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("P6\n2 2\n255\n").find("not a PFM"), std::string::npos);
  EXPECT_NE(error_of("Pf\n2 2\n-1.0\n" + std::string(17, '\0')).find("1 bytes after its 2x2x1"),
            std::string::npos);
  EXPECT_NE(error_of("Pf\n2 2\n-1.0\n" + std::string(15, '\0')).find("truncated"),
            std::string::npos);
  EXPECT_NE(error_of("Pf\n-2 2\n-1.0\n").find("width"), std::string::npos);
  EXPECT_NE(error_of("Pf\n2 99999999\n-1.0\n").find("height"), std::string::npos);
  EXPECT_NE(error_of("Pf\n2 2\n0\n").find("scale"), std::string::npos);
  EXPECT_NE(error_of("Pf\n2").find("ends before"), std::string::npos);
  EXPECT_NE(error_of("").find("ends before"), std::string::npos);
  EXPECT_NE(error_of("Pf\n1 1\n-1.0").find("not terminated"), std::string::npos);
  EXPECT_NE(error_of("Pf 1 1 -1.0x").find("scale"), std::string::npos);
}

}  // namespace
}  // namespace tristereo
