#include "classical/hole_fill.h"

#include <algorithm>

#include <gtest/gtest.h>

namespace tristereo {
namespace {

TEST(HoleFill, AHoleBetweenTwoValuesTakesTheSmallerAndARowsEndsTheirOneNeighbour) {
  cv::Mat d = (cv::Mat_<float>(4, 7) << 0, 0, 5, 0, 0, 9, 0,  // start, between, end
               9, 0, 0, 4, 4, 0, 6,                           // the smaller on either side
               0, 0, 0, 0, 0, 0, 0,                           // no kept value: stays 0
               -1, 3, 0, 3, 0, 0, 0);                         // negative values are holes
  fill_holes_with_background(d);
  const cv::Mat want = (cv::Mat_<float>(4, 7) << 5, 5, 5, 5, 5, 9, 9,  //
                        9, 4, 4, 4, 4, 4, 6,                           //
                        0, 0, 0, 0, 0, 0, 0,                           //
                        3, 3, 3, 3, 3, 3, 3);
  EXPECT_EQ(cv::norm(d, want, cv::NORM_INF), 0) << d;
}

// Against a plain per-pixel search for the two neighbours, on random maps with holes.
TEST(HoleFill, MatchesANaiveSearchForEachHolesNeighbours) {
  cv::RNG rng(7);
  cv::Mat d(13, 41, CV_32FC1);
  rng.fill(d, cv::RNG::UNIFORM, 1.0, 60.0);
  for (int i = 0; i < 300; ++i) d.at<float>(rng.uniform(0, d.rows), rng.uniform(0, d.cols)) = 0;
  cv::Mat want = d.clone();
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x) {
      if (d.at<float>(y, x) > 0) continue;
      float l = 0, r = 0;
      for (int u = x - 1; u >= 0 && l == 0; --u) l = std::max(0.0f, d.at<float>(y, u));
      for (int u = x + 1; u < d.cols && r == 0; ++u) r = std::max(0.0f, d.at<float>(y, u));
      want.at<float>(y, x) = l > 0 && r > 0 ? std::min(l, r) : std::max(l, r);
    }
  }
  fill_holes_with_background(d);
  EXPECT_EQ(cv::norm(d, want, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace tristereo
