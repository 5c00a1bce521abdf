#pragma once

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

}  // namespace tristereo::testing
