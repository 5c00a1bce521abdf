#include "data/hint_sampling.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"

namespace tristereo {
namespace {

DisparityMap plane(int h, int w, float d) {
  DisparityMap m{cv::Mat(h, w, CV_32F, cv::Scalar(d)), cv::Mat(h, w, CV_8U, cv::Scalar(1))};
  m.valid.rowRange(0, h / 2).setTo(0);  // the top half has no labels
  return m;
}

TEST(HintSampling, KeepsTheDensityOfTheLabelledPixelsAndOnlyThem) {
  const DisparityMap gt = plane(200, 300, 40.f);
  std::mt19937_64 rng(7);
  HintSampling s;
  s.density = 0.2;
  const cv::Mat h = sample_hints(gt, s, rng);
  EXPECT_EQ(cv::countNonZero(h.rowRange(0, 100)), 0);
  const double share = cv::countNonZero(h.rowRange(100, 200)) / 30000.0;
  EXPECT_NEAR(share, 0.2, 0.015);
  double lo = 0, hi = 0;
  cv::minMaxLoc(h, &lo, &hi, nullptr, nullptr, h > 0);
  EXPECT_EQ(lo, 40.0);  // no noise, no outliers: the labels' values
  EXPECT_EQ(hi, 40.0);
}

TEST(HintSampling, NoiseAndOutliersAsAsked) {
  const DisparityMap gt = plane(200, 300, 40.f);
  std::mt19937_64 rng(8);
  HintSampling s;
  s.density = 1;
  s.noise = 0.5;
  s.outliers = 0.1;
  s.maxdisp = 128;
  const cv::Mat h = sample_hints(gt, s, rng);
  int far = 0, near = 0;
  double sq = 0;
  for (int y = 100; y < 200; ++y)
    for (int x = 0; x < 300; ++x) {
      const float v = h.at<float>(y, x);
      ASSERT_GT(v, 0.f);
      ASSERT_LT(v, 128.f);
      if (std::abs(v - 40) > 3) {
        ++far;
      } else {
        ++near;
        sq += (v - 40) * (v - 40);
      }
    }
  // Outliers are uniform in (0, 128): about 95 % of them land beyond 3 px of the label.
  EXPECT_NEAR(far / 30000.0, 0.1 * (1 - 6.0 / 128), 0.01);
  EXPECT_NEAR(std::sqrt(sq / near), 0.5, 0.05);
}

TEST(HintSampling, SameSeedSameHintsAndBadSettingsAreErrors) {
  const DisparityMap gt = plane(40, 60, 10.f);
  std::mt19937_64 a(3), b(3);
  HintSampling s;
  s.noise = 1;
  EXPECT_EQ(cv::norm(sample_hints(gt, s, a), sample_hints(gt, s, b), cv::NORM_INF), 0.0);
  for (HintSampling bad : {HintSampling{1.5}, HintSampling{0.1, -1}, HintSampling{0.1, 0, 2},
                           HintSampling{0.1, 0, 0, 0}, HintSampling{std::nan("")}}) {
    EXPECT_THROW(sample_hints(gt, bad, a), Error);
  }
}

}  // namespace
}  // namespace tristereo
