#pragma once

// Images for the tri-sgm tests.

#include <opencv2/core.hpp>

namespace tristereo::testing {

// Uniform random 8-bit grey levels.
inline cv::Mat random_grey(int h, int w, int seed) {
  cv::Mat m(h, w, CV_8U);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

}  // namespace tristereo::testing
