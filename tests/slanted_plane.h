#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace tristereo::testing {

// A smooth random texture on a plane whose wide-scale disparity is d(x) = a + b x: the view at
// baseline share s (0 Left, 1 / r Middle, 1 Right) sees Left's x at x - s d(x). Truth by
// construction; views are float RGB in [0, 1].
struct SlantedPlane {
  int height, width;
  double a, b;
  cv::Mat texture;  // 4 x a random grid (2 px features), 8 px of margin

  SlantedPlane(int h, int w, double a_, double b_, int seed) : height(h), width(w), a(a_), b(b_) {
    cv::Mat coarse(h / 2 + 2, w / 2 + 2, CV_32F);
    cv::RNG(static_cast<uint64_t>(seed)).fill(coarse, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::resize(coarse, texture, cv::Size(), 4, 4, cv::INTER_CUBIC);
  }
  double disparity(int x) const { return a + b * x; }
  cv::Mat view(double share) const {
    cv::Mat mx(height, width, CV_32F), my(height, width, CV_32F);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        mx.at<float>(y, x) = static_cast<float>((x + share * a) / (1 - share * b)) + 8;
        my.at<float>(y, x) = static_cast<float>(y) + 8;
      }
    cv::Mat v, rgb;
    cv::remap(texture, v, mx, my, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::cvtColor(v, rgb, cv::COLOR_GRAY2RGB);
    return rgb;
  }
};

}  // namespace tristereo::testing
