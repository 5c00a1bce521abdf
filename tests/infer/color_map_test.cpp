#include "infer/color_map.h"

#include <gtest/gtest.h>

namespace tristereo {
namespace {

TEST(ColorMap, NearIsRedFarIsBlueInvalidIsBlack) {
  DisparityMap d{cv::Mat(1, 3, CV_32F), cv::Mat(1, 3, CV_8U)};
  d.value.at<float>(0, 0) = 0;
  d.value.at<float>(0, 1) = 100;
  d.value.at<float>(0, 2) = 50;
  d.valid = cv::Mat(1, 3, CV_8U, cv::Scalar(1));
  d.valid.at<uint8_t>(0, 2) = 0;
  const cv::Mat c = colorize_disparity(d, 100);
  ASSERT_EQ(c.type(), CV_8UC3);
  const cv::Vec3b far = c.at<cv::Vec3b>(0, 0), near = c.at<cv::Vec3b>(0, 1);
  EXPECT_GT(far[2], far[0]);    // RGB: blue dominates far
  EXPECT_GT(near[0], near[2]);  // red dominates near
  EXPECT_EQ(c.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));
  const cv::Mat legend = colorize_disparity_with_legend(d, 100);
  EXPECT_EQ(legend.cols, 3);
  EXPECT_GT(legend.rows, 1);
}

}  // namespace
}  // namespace tristereo
