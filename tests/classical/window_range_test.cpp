#include "classical/window_range.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "core/error.h"

namespace tristereo {
namespace {

// Disparities in 0.5..40 with a fifth of the pixels unknown (0 or negative).
cv::Mat disparity_with_holes(int h, int w) {
  cv::Mat d(h, w, CV_32F);
  cv::RNG rng(7);
  rng.fill(d, cv::RNG::UNIFORM, 0.5, 40.0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (rng.uniform(0, 5) == 0) d.at<float>(y, x) = rng.uniform(0, 2) ? 0.f : -3.f;
    }
  }
  return d;
}

TEST(WindowRange, EqualsTheKnownExtremesOfEachWindowByLoops) {
  const cv::Mat d = disparity_with_holes(13, 17);
  for (int r : {0, 1, 2, 4}) {
    const WindowRange got = window_range(d, r);
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < d.cols; ++x) {
        float low = std::numeric_limits<float>::max(), high = 0.f;
        for (int v = std::max(0, y - r); v <= std::min(d.rows - 1, y + r); ++v) {
          for (int u = std::max(0, x - r); u <= std::min(d.cols - 1, x + r); ++u) {
            const float value = d.at<float>(v, u);
            if (value <= 0) continue;
            low = std::min(low, value), high = std::max(high, value);
          }
        }
        ASSERT_EQ(got.low.at<float>(y, x), low) << "radius " << r << " at " << x << ", " << y;
        ASSERT_EQ(got.high.at<float>(y, x), high) << "radius " << r << " at " << x << ", " << y;
      }
    }
  }
}

TEST(WindowRange, SpanIsZeroWhereAWindowHasNoKnownPixel) {
  cv::Mat d = cv::Mat::zeros(6, 9, CV_32F);
  d.at<float>(1, 1) = 5.f, d.at<float>(1, 2) = 12.f;
  const cv::Mat span = window_span(d, 1);
  EXPECT_EQ(span.at<float>(0, 1), 7.f);  // sees both
  EXPECT_EQ(span.at<float>(2, 0), 0.f);  // sees only the 5
  EXPECT_EQ(span.at<float>(5, 8), 0.f);  // sees none
  EXPECT_THROW(window_range(cv::Mat::zeros(3, 3, CV_8U), 1), Error);
  EXPECT_THROW(window_range(d, -1), Error);
}

}  // namespace
}  // namespace tristereo
