#pragma once

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "data/sample.h"

namespace tristereo::testing {

// Samples `view` at (x - factor * d(x, y), y), bilinearly: the Left view seen through `view`.
inline cv::Mat warp_to_left(const cv::Mat& view, const cv::Mat& disparity, double factor) {
  cv::Mat map_x(disparity.size(), CV_32F), map_y(disparity.size(), CV_32F);
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x) {
      map_x.at<float>(y, x) = static_cast<float>(x - factor * disparity.at<float>(y, x));
      map_y.at<float>(y, x) = static_cast<float>(y);
    }
  cv::Mat out;
  cv::remap(view, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(-1));
  return out;
}

// Mean absolute colour difference over pixels where `mask` is set and the warp stayed inside.
inline double mean_abs_difference(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  double sum = 0;
  int64_t n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      if (!mask.at<uint8_t>(y, x)) continue;
      const cv::Vec3f p = a.at<cv::Vec3f>(y, x), q = b.at<cv::Vec3f>(y, x);
      if (q[0] < 0) continue;
      sum += (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2])) / 3;
      ++n;
    }
  return n ? sum / n : 1e9;
}

// Ground truth is right by construction when warping the other views with it reproduces Left
// far better than no warp does.
inline void expect_ground_truth_explains_views(const Sample& s, double ratio, bool check_middle) {
  const cv::Mat& d = s.disparity.value;
  const cv::Mat zero = cv::Mat::zeros(d.size(), CV_32F);
  const cv::Mat& mask = s.disparity.valid;
  const double warped = mean_abs_difference(s.left, warp_to_left(s.right, d, 1), mask);
  const double unwarped = mean_abs_difference(s.left, warp_to_left(s.right, zero, 1), mask);
  EXPECT_LT(warped, 0.5 * unwarped) << s.id << ": R warped " << warped << " vs " << unwarped;
  if (check_middle) {
    const double mid = mean_abs_difference(s.left, warp_to_left(s.middle, d, 1.0 / ratio), mask);
    const double mid0 = mean_abs_difference(s.left, warp_to_left(s.middle, zero, 1), mask);
    EXPECT_LT(mid, 0.6 * mid0) << s.id << ": M warped " << mid << " vs " << mid0;
  }
}

// The same for an L-shaped rig's Top (above Left, its match d / ratio further down): the rows'
// warp on the transposed views.
inline void expect_ground_truth_explains_top(const Sample& s, double ratio) {
  const cv::Mat d = s.disparity.value.t(), mask = s.disparity.valid.t();
  const cv::Mat left = s.left.t(), top = s.top.t();
  const double warped = mean_abs_difference(left, warp_to_left(top, d, -1.0 / ratio), mask);
  const double unwarped =
      mean_abs_difference(left, warp_to_left(top, cv::Mat::zeros(d.size(), CV_32F), 1), mask);
  EXPECT_LT(warped, 0.6 * unwarped) << s.id << ": T warped " << warped << " vs " << unwarped;
}

}  // namespace tristereo::testing
