#include "classical/tri_sgm.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "classical/weighted_median.h"
#include "random_grey.h"

namespace tristereo {
namespace {

using testing::random_grey;

// Winner-takes-all and the left-right check from their definitions: the lowest cost (lowest d
// among equal ones) with its parabola, the margin to the best beyond +-1, and the other view's
// pixel xo's disparity as the lowest-cost (x, d) with x - round(d * scale) = xo, over every x.
TriSgmResult naive_select(const Volume<uint16_t>& s, const TriSgmOptions& o) {
  const double scale = o.views != TriSgmViews::kWide ? 1.0 / o.ratio : 1.0;
  TriSgmResult r{cv::Mat::zeros(s.height, s.width, CV_32F),
                 cv::Mat::zeros(s.height, s.width, CV_32F)};
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const uint16_t* c = s.at(y, x);
      const int b = static_cast<int>(std::min_element(c, c + s.depth) - c);
      int second = std::numeric_limits<int>::max();
      for (int d = 0; d < s.depth; ++d)
        if (std::abs(d - b) > 1) second = std::min(second, int(c[d]));
      const double margin = second == std::numeric_limits<int>::max()
                                ? 1.0
                                : (second - c[b]) / std::max(1.0, double(second));
      double d = b;
      if (b > 0 && b + 1 < s.depth && c[b - 1] - 2 * c[b] + c[b + 1] > 0)
        d += 0.5 * (c[b - 1] - c[b + 1]) / (c[b - 1] - 2 * c[b] + c[b + 1]);
      const int xo = x - static_cast<int>(std::lround(b * scale));
      int other = -1, best = std::numeric_limits<int>::max();
      for (int xx = 0; xo >= 0 && xx < s.width; ++xx)
        for (int dd = 0; dd < s.depth; ++dd)
          if (xx - std::lround(dd * scale) == xo && s.at(y, xx)[dd] < best)
            best = s.at(y, xx)[dd], other = dd;
      if (xo >= 0 && std::abs(other - b) > o.lr_max_diff) continue;
      r.disparity.at<float>(y, x) = static_cast<float>(d);
      r.confidence.at<float>(y, x) = static_cast<float>(std::clamp(margin, 0.0, 1.0));
    }
  }
  return r;
}

TEST(TriSgm, SelectEqualsTheNaiveWinnerAndLeftRightCheck) {
  std::mt19937 rng(12);
  for (const double ratio : {1.0, 2.0, 2.5, 3.0}) {
    for (const TriSgmViews views : {TriSgmViews::kWide, TriSgmViews::kBoth}) {
      TriSgmOptions o;
      o.maxdisp = 24;
      o.ratio = ratio;
      o.views = views;
      o.median = 0;
      o.speckle_window = 0;
      Volume<uint16_t> s(6, 41, o.maxdisp);
      // Few distinct costs, so that ties between levels and between pixels are common.
      for (auto& c : s.data) c = static_cast<uint16_t>(100 + rng() % 12);
      const TriSgmResult fast = tri_sgm_select(s, random_grey(6, 41, 3), o);
      const TriSgmResult naive = naive_select(s, o);
      EXPECT_EQ(cv::countNonZero(fast.disparity != naive.disparity), 0) << "ratio " << ratio;
      EXPECT_EQ(cv::countNonZero(fast.confidence != naive.confidence), 0) << "ratio " << ratio;
      EXPECT_GT(cv::countNonZero(naive.disparity == 0), 0);  // the check removed some
    }
  }
}

TEST(TriSgm, MedianRemovesAnOutlierAndKeepsPlanesAndHoles) {
  const int h = 24, w = 32;
  cv::Mat d(h, w, CV_32F);
  auto plane = [](int y, int x) { return 10 + 0.3 * x + 0.2 * y; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.at<float>(y, x) = static_cast<float>(plane(y, x));
  d.at<float>(6, 8) = 50;  // an outlier
  d.at<float>(5, 20) = 0;  // a single hole
  d(cv::Rect(3, 14, 5, 5)).setTo(0);
  d.at<float>(16, 5) = 7;  // a pixel amid holes: its median is a hole
  const cv::Mat before = d.clone();
  median_filter_disparity(d, 3);
  // The median of a plane over a symmetric window is the plane: pixels whose window holds no
  // outlier and no hole keep their value.
  for (int y = 1; y < h - 1; ++y)
    for (int x = 1; x < w - 1; ++x) {
      const bool near_outlier = std::abs(y - 6) <= 1 && std::abs(x - 8) <= 1;
      const bool near_hole = (std::abs(y - 5) <= 1 && std::abs(x - 20) <= 1) ||
                             (y >= 13 && y <= 19 && x >= 2 && x <= 8);
      if (near_outlier || near_hole) continue;
      EXPECT_NEAR(d.at<float>(y, x), plane(y, x), 1e-4) << y << ", " << x;
    }
  // The outlier takes its neighbours' median: the plane plus the smallest positive step (0.1).
  EXPECT_NEAR(d.at<float>(6, 8), plane(6, 8), 0.15);
  EXPECT_EQ(d.at<float>(5, 20), 0.0f);
  EXPECT_EQ(cv::countNonZero(d(cv::Rect(3, 14, 5, 5))), 1);
  EXPECT_EQ(d.at<float>(16, 5), before.at<float>(16, 5));
  cv::Mat wrong(4, 4, CV_8U);
  EXPECT_ANY_THROW(median_filter_disparity(wrong, 3));
}

TEST(TriSgm, WeightedMedianAtEdgesAndThePlainMedianElsewhere) {
  // A blurred depth edge (10 -> 30 over columns 19..21) under a sharp grey edge at column 20,
  // and sub-pixel noise (+-0.3) on both planes.
  const int h = 24, w = 40;
  cv::Mat d(h, w, CV_32F), noise(h, w, CV_32F), grey(h, w, CV_8U, cv::Scalar(60));
  grey.colRange(20, w).setTo(180);
  cv::RNG(5).fill(noise, cv::RNG::UNIFORM, -0.3, 0.3);
  for (int x = 0; x < w; ++x) d.col(x).setTo(x < 19 ? 10.f : x > 21 ? 30.f : 15.f + 5.f * (x - 19));
  d += noise;
  TriSgmOptions o;
  // The default: the weighted median of 15 x 15 windows (sigma 10) everywhere.
  cv::Mat everywhere = d.clone();
  tri_sgm_median(everywhere, grey, o);
  EXPECT_EQ(cv::norm(everywhere, weighted_median_exact(d, grey, {7, 10.0}, 1), cv::NORM_INF), 0);
  o.median = 9;  // 9 x 9 at spans above 4 px, the 3 x 3 median elsewhere
  o.median_span = 4;
  cv::Mat got = d.clone();
  tri_sgm_median(got, grey, o);
  const cv::Mat weighted = weighted_median_exact(d, grey, {4, 10.0}, 1);
  cv::Mat plain = d.clone();
  median_filter_disparity(plain, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      // Windows that reach column 19, 20 or 21 span at least 5 - 0.6 px; the others one plane.
      const cv::Mat& want = x >= 15 && x <= 25 ? weighted : plain;
      ASSERT_EQ(got.at<float>(y, x), want.at<float>(y, x)) << x << ", " << y;
    }
  }
  EXPECT_GT(cv::norm(weighted, plain, cv::NORM_INF), 1);  // the two differ: the test can fail
  // The edge is where the grey edge is.
  for (int y = 0; y < h; ++y) {
    EXPECT_NEAR(got.at<float>(y, 19), 10, 0.3);
    EXPECT_NEAR(got.at<float>(y, 20), 30, 0.3);
  }
  o.median_sigma = 0;
  o.median = 3;
  cv::Mat only_plain = d.clone();
  tri_sgm_median(only_plain, grey, o);
  EXPECT_EQ(cv::norm(only_plain, plain, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace tristereo
