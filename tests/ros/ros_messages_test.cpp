#include "ros/ros_messages.h"

#include <gtest/gtest.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <string>

#include "core/error.h"
#include "data/image_codec.h"

namespace tristereo::ros_bridge {
namespace {

// A rectified camera's info as ROS drivers publish it: P = [f 0 cx -f B; 0 f cy 0; 0 0 1 0].
sensor_msgs::CameraInfo info(double f, double cx, double cy, double offset) {
  sensor_msgs::CameraInfo c;
  c.width = 640;
  c.height = 480;
  c.P = {f, 0, cx, -f * offset, 0, f, cy, 0, 0, 0, 1, 0};
  return c;
}

std::string message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(RosMessages, TheRigComesFromTheProjectionsOfTheThreeCameraInfos) {
  const RigGeometry rig = rig_from_camera_info(info(500, 320, 240, 0), info(500, 320, 240, 0.1),
                                               info(500, 320, 240, 0.3));
  EXPECT_DOUBLE_EQ(rig.focal_px, 500);
  EXPECT_DOUBLE_EQ(rig.cx, 320);
  EXPECT_DOUBLE_EQ(rig.cy, 240);
  EXPECT_NEAR(rig.baseline_lm, 0.1, 1e-12);
  EXPECT_NEAR(rig.baseline_lr, 0.3, 1e-12);
  EXPECT_NEAR(rig.ratio(), 3.0, 1e-9);
  EXPECT_EQ(rig.width, 640);
  // Offsets are taken from Left's, wherever the rig's origin lies.
  const RigGeometry shifted = rig_from_camera_info(
      info(500, 320, 240, -0.05), info(500, 320, 240, 0.05), info(500, 320, 240, 0.25));
  EXPECT_NEAR(shifted.baseline_lm, 0.1, 1e-12);
  EXPECT_NEAR(shifted.baseline_lr, 0.3, 1e-12);
  // A stereo pair: Right's info as Middle's, one baseline, ratio 1.
  const RigGeometry pair = rig_from_camera_info(info(500, 320, 240, 0), info(500, 320, 240, 0.2),
                                                info(500, 320, 240, 0.2));
  EXPECT_NEAR(pair.ratio(), 1.0, 1e-12);
}

TEST(RosMessages, AnLShapedRigsTopGivesItsBaselineByP7) {
  sensor_msgs::CameraInfo top = info(500, 320, 240, 0);
  top.P[7] = 500 * 0.15;  // 0.15 m above Left
  const RigGeometry rig = rig_from_camera_info(
      info(500, 320, 240, 0), top, info(500, 320, 240, 0.3), "/rig", RigLayout::kLShaped);
  EXPECT_EQ(rig.layout, RigLayout::kLShaped);
  EXPECT_NEAR(rig.baseline_lt, 0.15, 1e-12);
  EXPECT_NEAR(rig.baseline_lr, 0.3, 1e-12);
  EXPECT_NEAR(rig.ratio(), 2.0, 1e-9);
  // Its camera_info says it is Top (a vertical offset, no horizontal one); a Middle's does not.
  EXPECT_EQ(layout_of_second_camera(top), RigLayout::kLShaped);
  EXPECT_EQ(layout_of_second_camera(info(500, 320, 240, 0.1)), RigLayout::kInline);
  // Top below Left (P[7] < 0), or a Top on Left's row (no P[7]): refused, naming the topics.
  top.P[7] = -500 * 0.15;
  const std::string below = message([&] {
    rig_from_camera_info(info(500, 320, 240, 0), top, info(500, 320, 240, 0.3), "/rig",
                         RigLayout::kLShaped);
  });
  EXPECT_NE(below.find("/rig: the baselines from the projections"), std::string::npos) << below;
  EXPECT_NE(below.find("P[7] = f B for Top above Left"), std::string::npos) << below;
  EXPECT_NE(message([&] {
              rig_from_camera_info(info(500, 320, 240, 0), info(500, 320, 240, 0.1),
                                   info(500, 320, 240, 0.3), "/rig", RigLayout::kLShaped);
            }).find("must be positive"),
            std::string::npos);
}

TEST(RosMessages, CameraInfosThatDescribeNoRectifiedRigAreErrorsNamingTheTopics) {
  sensor_msgs::CameraInfo raw = info(500, 320, 240, 0.1);
  raw.P = {};  // a camera_info without a projection
  EXPECT_NE(message([&] {
              rig_from_camera_info(info(500, 320, 240, 0), raw, info(500, 320, 240, 0.3), "/rig");
            }).find("/rig: a camera_info without a projection"),
            std::string::npos);
  EXPECT_NE(message([&] {
              rig_from_camera_info(info(500, 320, 240, 0), info(510, 320, 240, 0.1),
                                   info(500, 320, 240, 0.3), "/rig");
            }).find("focal lengths differ"),
            std::string::npos);
  EXPECT_NE(message([&] {
              rig_from_camera_info(info(500, 320, 240, 0), info(500, 320, 240, -0.1),
                                   info(500, 320, 240, 0.3), "/rig");
            }).find("must be positive"),
            std::string::npos);
  // Middle beyond Right: the rig's own check.
  EXPECT_NE(message([&] {
              rig_from_camera_info(info(500, 320, 240, 0), info(500, 320, 240, 0.4),
                                   info(500, 320, 240, 0.3), "/rig");
            }).find("baseline_lr"),
            std::string::npos);
}

TEST(RosMessages, TheDisparityImageCarriesTheWidePairsGeometryAndMarksUnknownPixelsInvalid) {
  RigGeometry rig;
  rig.focal_px = 400;
  rig.baseline_lm = 0.1;
  rig.baseline_lr = 0.25;
  cv::Mat d(3, 4, CV_32FC1, cv::Scalar(12.5f));
  d.at<float>(1, 2) = 0;  // unknown
  std_msgs::Header h;
  h.stamp = ros::Time(12, 500);
  h.frame_id = "left_optical";
  const stereo_msgs::DisparityImage m = disparity_message(d, rig, 128, 1.0 / 16, h);
  EXPECT_FLOAT_EQ(m.f, 400);
  EXPECT_FLOAT_EQ(m.T, 0.25);
  EXPECT_FLOAT_EQ(m.min_disparity, 0);
  EXPECT_FLOAT_EQ(m.max_disparity, 128);
  EXPECT_FLOAT_EQ(m.delta_d, 1.0f / 16);
  EXPECT_EQ(m.header.stamp, h.stamp);
  EXPECT_EQ(m.image.header.frame_id, "left_optical");
  EXPECT_EQ(m.image.encoding, sensor_msgs::image_encodings::TYPE_32FC1);
  ASSERT_EQ(m.image.width, 4u);
  ASSERT_EQ(m.image.height, 3u);
  auto at = [&](int y, int x) {
    float v;
    std::memcpy(&v, &m.image.data[y * m.image.step + x * 4], 4);
    return v;
  };
  EXPECT_FLOAT_EQ(at(0, 0), 12.5f);
  EXPECT_LT(at(1, 2), m.min_disparity);  // invalid, as consumers of stereo_image_proc test it
  // Z = f T / d, as the message's comment defines it.
  EXPECT_NEAR(m.f * m.T / at(2, 3), rig.depth(12.5), 1e-6);
}

TEST(RosMessages, ThePointCloudIsOrganisedWithTheLeftColoursAndNanWhereUnknownOrTooFar) {
  RigGeometry rig;
  rig.focal_px = 100;
  rig.cx = 1.5;
  rig.cy = 1;
  rig.baseline_lm = 0.1;
  rig.baseline_lr = 0.2;
  cv::Mat d(2, 3, CV_32FC1, cv::Scalar(4.0f));  // 5 m
  d.at<float>(0, 1) = 0;                        // unknown
  d.at<float>(1, 2) = 0.1f;                     // 200 m: beyond max_depth
  cv::Mat left(2, 3, CV_32FC3, cv::Scalar(1.0f, 0.5f, 0.0f));
  std_msgs::Header h;
  const sensor_msgs::PointCloud2 cloud = point_cloud_message(d, left, rig, 100, h);
  EXPECT_EQ(cloud.height, 2u);
  EXPECT_EQ(cloud.width, 3u);
  EXPECT_FALSE(cloud.is_dense);
  sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  sensor_msgs::PointCloud2ConstIterator<uint8_t> r(cloud, "r"), g(cloud, "g"), b(cloud, "b");
  for (int v = 0; v < 2; ++v) {
    for (int u = 0; u < 3; ++u, ++x, ++y, ++z, ++r, ++g, ++b) {
      if ((v == 0 && u == 1) || (v == 1 && u == 2)) {
        EXPECT_TRUE(std::isnan(*z)) << u << "," << v;
        continue;
      }
      const RigGeometry::Point p = rig.point(u, v, 4.0);
      EXPECT_FLOAT_EQ(*x, static_cast<float>(p.x));
      EXPECT_FLOAT_EQ(*y, static_cast<float>(p.y));
      EXPECT_FLOAT_EQ(*z, 5.0f);
      EXPECT_EQ(*r, 255);
      EXPECT_EQ(*g, 128);
      EXPECT_EQ(*b, 0);
    }
  }
  EXPECT_TRUE(std::isnan(depth_with_nan(d, rig).at<float>(0, 1)));
  EXPECT_FLOAT_EQ(depth_with_nan(d, rig).at<float>(0, 0), 5.0f);
}

sensor_msgs::Image image(const std::string& encoding, const cv::Mat& pixels) {
  sensor_msgs::Image m;
  m.encoding = encoding;
  m.width = static_cast<uint32_t>(pixels.cols);
  m.height = static_cast<uint32_t>(pixels.rows);
  m.step = static_cast<uint32_t>(pixels.cols * pixels.elemSize());
  m.data.assign(pixels.datastart, pixels.dataend);
  return m;
}

TEST(RosMessages, ImagesOfEachCommonEncodingBecomeRgbViewsInZeroToOne) {
  const cv::Mat bgr(1, 2, CV_8UC3, cv::Scalar(255, 0, 51));  // B G R
  const cv::Mat v = view_from_message(image("bgr8", bgr), "/left/image_rect");
  ASSERT_EQ(v.type(), CV_32FC3);
  EXPECT_FLOAT_EQ(v.at<cv::Vec3f>(0, 1)[0], 51 / 255.0f);  // red first
  EXPECT_FLOAT_EQ(v.at<cv::Vec3f>(0, 1)[2], 1.0f);
  const cv::Mat grey(2, 2, CV_8UC1, cv::Scalar(102));
  const cv::Mat g = view_from_message(image("mono8", grey), "/left/image_rect");
  EXPECT_FLOAT_EQ(g.at<cv::Vec3f>(1, 1)[1], 0.4f);
  const cv::Mat deep(2, 2, CV_16UC1, cv::Scalar(65535));
  EXPECT_FLOAT_EQ(view_from_message(image("mono16", deep), "/l").at<cv::Vec3f>(0, 0)[0], 1.0f);
  const std::string e =
      message([&] { view_from_message(image("nonsense", grey), "/middle/image_rect"); });
  EXPECT_NE(e.find("/middle/image_rect"), std::string::npos) << e;
  EXPECT_NE(e.find("'nonsense'"), std::string::npos) << e;
  // A message whose data does not fill its rows (a truncated or forged message).
  sensor_msgs::Image short_rows = image("mono8", grey);
  short_rows.data.resize(3);
  const std::string t = message([&] { view_from_message(short_rows, "/left/image_rect"); });
  EXPECT_NE(t.find("/left/image_rect"), std::string::npos) << t;
  EXPECT_NE(t.find("wrongly formed"), std::string::npos) << t;
}

sensor_msgs::CompressedImage compressed(const std::string& format, const cv::Mat& pixels,
                                        const std::string& extension) {
  sensor_msgs::CompressedImage m;
  m.header.stamp = ros::Time(7, 5);
  m.format = format;
  m.data = encode_image(pixels, extension, "test");
  return m;
}

// Compressed topics as compressed_image_transport writes them: the view equals the raw
// message's (exactly for PNG; for JPEG within its loss), the header kept, Bayer debayered.
TEST(RosMessages, CompressedImagesBecomeTheViewsOfTheImagesTheyHold) {
  cv::Mat bgr(24, 32, CV_8UC3);
  cv::randu(bgr, 0, 256);
  const cv::Mat raw = view_from_message(image("bgr8", bgr), "/l");
  const sensor_msgs::CompressedImage png = compressed("bgr8; png compressed bgr8", bgr, ".png");
  EXPECT_EQ(cv::norm(view_from_compressed(png, "/l"), raw, cv::NORM_INF), 0);
  EXPECT_EQ(image_from_compressed(png, "/l")->header.stamp, ros::Time(7, 5));
  EXPECT_EQ(cv::norm(view_from_compressed(compressed("png", bgr, ".png"), "/l"), raw, cv::NORM_INF),
            0)
      << "the older format field";
  // JPEG of a smooth image: within a few levels of 255.
  cv::Mat smooth(24, 32, CV_8UC3);
  for (int y = 0; y < smooth.rows; ++y) {
    for (int x = 0; x < smooth.cols; ++x) smooth.at<cv::Vec3b>(y, x) = cv::Vec3b(4 * x, 8 * y, 100);
  }
  const double jpeg =
      cv::norm(view_from_compressed(compressed("rgb8; jpeg compressed bgr8", smooth, ".jpg"), "/l"),
               view_from_message(image("bgr8", smooth), "/l"), cv::NORM_INF);
  EXPECT_LT(jpeg, 8 / 255.0) << jpeg * 255 << " levels";
  // 16-bit grey in PNG, and a Bayer mosaic in PNG as the raw Bayer message.
  cv::Mat deep(8, 8, CV_16UC1);
  cv::randu(deep, 0, 65536);
  EXPECT_EQ(cv::norm(view_from_compressed(compressed("mono16; png compressed", deep, ".png"), "/l"),
                     view_from_message(image("mono16", deep), "/l"), cv::NORM_INF),
            0);
  cv::Mat mosaic(16, 16, CV_8UC1);
  cv::randu(mosaic, 0, 256);
  EXPECT_EQ(cv::norm(view_from_compressed(compressed("bayer_rggb8; png compressed", mosaic, ".png"),
                                          "/l"),
                     view_from_message(image("bayer_rggb8", mosaic), "/l"), cv::NORM_INF),
            0);
  // Bytes that are no image name the topic.
  sensor_msgs::CompressedImage broken = png;
  broken.data.resize(20);
  const std::string e =
      message([&] { view_from_compressed(broken, "/middle/image_rect/compressed"); });
  EXPECT_NE(e.find("/middle/image_rect/compressed: a compressed image"), std::string::npos) << e;
}

}  // namespace
}  // namespace tristereo::ros_bridge
