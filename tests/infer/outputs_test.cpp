#include "infer/outputs.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "data/pfm.h"
#include "test_util.h"

namespace tristereo {
namespace {

RigGeometry test_rig() {
  RigGeometry r;
  r.focal_px = 100;
  r.cx = 1.5;
  r.cy = 0.5;
  r.baseline_lm = 0.1;
  r.baseline_lr = 0.2;
  return r;
}

TEST(Outputs, DepthIsFocalTimesBaselineOverDisparity) {
  cv::Mat d = (cv::Mat_<float>(1, 3) << 10, 0, 40);
  const cv::Mat z = depth_from_disparity(d, test_rig());
  EXPECT_FLOAT_EQ(z.at<float>(0, 0), 2.0f);
  EXPECT_FLOAT_EQ(z.at<float>(0, 1), 0.0f);
  EXPECT_FLOAT_EQ(z.at<float>(0, 2), 0.5f);
}

TEST(Outputs, PointCloudIsAValidBinaryPly) {
  testing::TempDir dir;
  cv::Mat d = (cv::Mat_<float>(2, 4) << 10, 20, 0, 40, 10, 0.1f, 10, 10);  // 0.1 px: 200 m
  cv::Mat left(2, 4, CV_32FC3, cv::Scalar(1.0f, 0.5f, 0.0f));
  const int64_t n = write_point_cloud_ply(dir.file("p.ply"), d, left, test_rig(), 100.0);
  EXPECT_EQ(n, 6);  // one zero and one beyond 100 m left out
  std::ifstream in(dir.file("p.ply"), std::ios::binary);
  std::string line, header;
  int64_t vertices = -1;
  while (std::getline(in, line) && line != "end_header") {
    header += line + "\n";
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoll(line.substr(15));
  }
  EXPECT_EQ(header.substr(0, 4), "ply\n");
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_EQ(vertices, 6);
  std::vector<char> body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(body.size(), 6u * 15u);
  float xyz[3];
  std::memcpy(xyz, body.data(), 12);  // pixel (0, 0), d = 10: z = 2 m
  EXPECT_FLOAT_EQ(xyz[2], 2.0f);
  EXPECT_FLOAT_EQ(xyz[0], -1.5f * 2.0f / 100.0f);
  EXPECT_EQ(static_cast<uint8_t>(body[12]), 255);
  EXPECT_EQ(static_cast<uint8_t>(body[13]), 128);
}

TEST(Outputs, WritePredictionWritesWhatIsAsked) {
  testing::TempDir dir;
  cv::Mat d(8, 8, CV_32F, cv::Scalar(5.0f));
  cv::Mat left(8, 8, CV_32FC3, cv::Scalar::all(0.5f));
  const RigGeometry rig = test_rig();
  auto files = write_prediction(dir.file("a"), left, d, &rig, {});
  EXPECT_EQ(files.size(), 5u);
  EXPECT_EQ(cv::norm(read_pfm(dir.file("a/disparity.pfm")), d, cv::NORM_INF), 0);
  OutputOptions o;
  o.ply = false;
  o.color = false;
  files = write_prediction(dir.file("b"), left, d, nullptr, o);
  EXPECT_EQ(files.size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(dir.file("b/depth.pfm")));
  // A second run into "a" without a rig and without the PNG: the first run's depth, points and
  // PNG go, what it writes stays, and a file of the user's is left alone.
  std::ofstream(dir.file("a/notes.txt")) << "mine";
  o = OutputOptions{};
  o.png = false;
  files = write_prediction(dir.file("a"), left, d, nullptr, o);
  const std::vector<std::string> removed = remove_stale_outputs(dir.file("a"), files);
  EXPECT_EQ(removed.size(), 3u);
  for (const char* gone : {"a/depth.pfm", "a/points.ply", "a/disparity.png"}) {
    EXPECT_FALSE(std::filesystem::exists(dir.file(gone))) << gone;
  }
  for (const char* kept : {"a/disparity.pfm", "a/disparity_color.png", "a/notes.txt"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.file(kept))) << kept;
  }
}

}  // namespace
}  // namespace tristereo
