#include "classical/weighted_median.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>
#include <vector>

#include "core/error.h"

namespace tristereo {
namespace {

// A guide with a sharp colour edge at column `edge` (dark left, bright right).
cv::Mat step_guide(int h, int w, int edge) {
  cv::Mat g(h, w, CV_32FC3, cv::Scalar(0.2, 0.25, 0.3));
  g.colRange(edge, w).setTo(cv::Scalar(0.8, 0.7, 0.75));
  return g;
}

TEST(WeightedMedian, MovesABlurredDepthEdgeToTheGuidesColourEdge) {
  // The network's kind of edge: 10 px left of column 20, 30 px right of it, spread linearly over
  // columns 18..22. Within radius 6 a dark pixel sees at most two ramp values beside at least
  // five of 10, so the truth is 10 left of the edge and 30 right of it, at every pixel.
  const int h = 24, w = 40, edge = 20;
  cv::Mat d(h, w, CV_32F);
  for (int x = 0; x < w; ++x) {
    const float v = x < 18 ? 10.f : x > 22 ? 30.f : 10.f + 20.f * (x - 17) / 6.f;
    d.col(x).setTo(v);
  }
  WeightedMedianOptions o;
  o.radius = 6;
  const cv::Mat r = weighted_median_refine(d, step_guide(h, w, edge), o);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      ASSERT_NEAR(r.at<float>(y, x), x < edge ? 10.f : 30.f, 0.01f)
          << "at (" << x << ", " << y << ")";
    }
  }
}

TEST(WeightedMedian, KeepsASubPixelPlaneWithinHalfAValueLevel) {
  // A slanted plane under a uniform guide: every window is symmetric about its centre, whose
  // value is therefore the median, up to the filter's 256 levels over the map's value range.
  const int h = 30, w = 50;
  cv::Mat d(h, w, CV_32F), g(h, w, CV_8UC3, cv::Scalar(90, 120, 60));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) d.at<float>(y, x) = 12.3f + 0.137f * x + 0.051f * y;
  }
  WeightedMedianOptions o;
  o.radius = 4;
  const cv::Mat r = weighted_median_refine(d, g, o);
  double lo = 0, hi = 0;
  cv::minMaxLoc(d, &lo, &hi);
  // Away from the borders, where windows are not symmetric.
  const cv::Rect inner(4, 4, w - 8, h - 8);
  EXPECT_LE(cv::norm(r(inner), d(inner), cv::NORM_INF), (hi - lo) / 255 / 2 + 1e-4);
}

TEST(WeightedMedian, HolesNeitherCountNorChange) {
  // A plane at 10 with a hole band: without the mask the zeros would pull the median down.
  const int h = 20, w = 30;
  cv::Mat d(h, w, CV_32F, cv::Scalar(10));
  d.colRange(12, 16).setTo(0);
  WeightedMedianOptions o;
  o.radius = 5;
  const cv::Mat r = weighted_median_refine(d, step_guide(h, w, w), o);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      ASSERT_FLOAT_EQ(r.at<float>(y, x), x >= 12 && x < 16 ? 0.f : 10.f) << x << ", " << y;
    }
  }
}

TEST(WeightedMedian, UnsurePixelsCountInNoWindowAndTakeTheirSureNeighboursValue) {
  // A plane at 10 under one colour, with a band of wrong values (40) 2 x radius wide: unmasked
  // they are the median inside the band; below min_confidence they count in
  // no window and take 10. A pixel whose window holds no sure pixel (the unsure corner block,
  // apart from the band) keeps its value.
  const int h = 30, w = 40;
  cv::Mat d(h, w, CV_32F, cv::Scalar(10)), c(h, w, CV_32F, cv::Scalar(0.9));
  d.colRange(14, 20).setTo(40);
  c.colRange(14, 20).setTo(0.2);
  d(cv::Rect(28, 0, 12, 12)).setTo(25);
  c(cv::Rect(28, 0, 12, 12)).setTo(0.1);
  WeightedMedianOptions o;
  o.radius = 3;
  o.min_confidence = 0.5;
  const cv::Mat g = step_guide(h, w, w);
  EXPECT_FLOAT_EQ(weighted_median_refine(d, g, o).at<float>(20, 16), 40.f);
  const cv::Mat r = weighted_median_refine(d, g, o, c);
  for (int y = 14; y < h; ++y) {
    for (int x = 14; x < 20; ++x) ASSERT_FLOAT_EQ(r.at<float>(y, x), 10.f) << x << ", " << y;
  }
  EXPECT_FLOAT_EQ(r.at<float>(2, 37), 25.f);  // no sure pixel within 3
  EXPECT_FLOAT_EQ(r.at<float>(20, 5), 10.f);
  // 0: every known pixel counts, as without a map.
  o.min_confidence = 0;
  EXPECT_EQ(
      cv::norm(weighted_median_refine(d, g, o, c), weighted_median_refine(d, g, o), cv::NORM_INF),
      0);
  o.min_confidence = 1.5;
  EXPECT_THROW(weighted_median_refine(d, g, o, c), Error);
  o.min_confidence = 0.5;
  EXPECT_THROW(weighted_median_refine(d, g, o, cv::Mat(h, w, CV_8U)), Error);
}

TEST(WeightedMedian, GivesTheSameResultOnEveryCallAndLeavesTheCallersRngAlone) {
  // OpenCV's filter draws from cv::theRNG(); the result must not depend on its state.
  const int h = 48, w = 64;
  cv::Mat d(h, w, CV_32F), g(h, w, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(d, cv::RNG::UNIFORM, 1.0, 60.0);
  rng.fill(g, cv::RNG::UNIFORM, 0, 256);
  WeightedMedianOptions o;
  o.radius = 5;
  const cv::Mat first = weighted_median_refine(d, g, o);
  cv::theRNG().state = 987654321;
  const cv::Mat second = weighted_median_refine(d, g, o);
  EXPECT_EQ(cv::norm(first, second, cv::NORM_INF), 0);
  EXPECT_EQ(cv::theRNG().state, 987654321u);
}

TEST(WeightedMedian, FiltersOnTwoThreadsAtOnceGiveEachTheResultItGivesAlone) {
  // OpenCV's filter keeps scratch state in static variables: two filters at once (two threads
  // predicting with one Python Predictor) changed each other's output.
  const int h = 48, w = 64;
  cv::Mat d(h, w, CV_32F), g(h, w, CV_8UC3), g2(h, w, CV_8UC3);
  cv::RNG rng(12);
  rng.fill(d, cv::RNG::UNIFORM, 1.0, 60.0);
  rng.fill(g, cv::RNG::UNIFORM, 0, 256);
  rng.fill(g2, cv::RNG::UNIFORM, 0, 256);
  WeightedMedianOptions o;
  o.radius = 5;
  const cv::Mat alone[2] = {weighted_median_refine(d, g, o), weighted_median_refine(d, g2, o)};
  double worst[2] = {0, 0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20; ++i) {
        const cv::Mat again = weighted_median_refine(d, t == 0 ? g : g2, o);
        worst[t] = std::max(worst[t], cv::norm(again, alone[t], cv::NORM_INF));
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(worst[0], 0);
  EXPECT_EQ(worst[1], 0);
}

TEST(WeightedMedian, OffIsACopyAndBadInputIsRefused) {
  cv::Mat d(8, 8, CV_32F, cv::Scalar(5)), g = step_guide(8, 8, 4);
  EXPECT_EQ(cv::norm(weighted_median_refine(d, g, WeightedMedianOptions::off()), d, cv::NORM_INF),
            0);
  WeightedMedianOptions o;
  o.radius = -1;
  EXPECT_THROW(weighted_median_refine(d, g, o), Error);
  o.radius = 3;
  o.sigma = 0;
  EXPECT_THROW(weighted_median_refine(d, g, o), Error);
  o.sigma = 20;
  EXPECT_THROW(weighted_median_refine(d, step_guide(8, 9, 4), o), Error);
  EXPECT_THROW(weighted_median_refine(cv::Mat(8, 8, CV_8U), g, o), Error);
}

// The weighted median by its definition: the valid neighbours sorted by value, the first whose
// cumulative weight reaches half the total (the weights in 1/4096, as weighted_median_exact).
cv::Mat naive_weighted_median(const cv::Mat& d, const cv::Mat& grey, int r, double sigma) {
  cv::Mat out = d.clone();
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x) {
      if (!(d.at<float>(y, x) > 0)) continue;
      std::vector<std::pair<float, long>> window;
      long total = 0;
      for (int v = std::max(0, y - r); v <= std::min(d.rows - 1, y + r); ++v) {
        for (int u = std::max(0, x - r); u <= std::min(d.cols - 1, x + r); ++u) {
          if (!(d.at<float>(v, u) > 0)) continue;
          const double di = grey.at<uint8_t>(v, u) - grey.at<uint8_t>(y, x);
          window.emplace_back(d.at<float>(v, u),
                              std::lround(4096 * std::exp(-di * di / (2 * sigma * sigma))));
          total += window.back().second;
        }
      }
      std::sort(window.begin(), window.end());
      long sum = 0;
      for (const auto& [value, weight] : window) {
        sum += weight;
        if (2 * sum >= total) {
          out.at<float>(y, x) = value;
          break;
        }
      }
    }
  }
  return out;
}

TEST(WeightedMedianExact, EqualsTheMedianByItsDefinition) {
  // Values on a coarse grid (many ties, as flat regions have), a fine one, and a fine one over a
  // wide range (coarser keys than 1/256 px), holes among them; both kernels (the portable one
  // and the AVX-512 one, where the CPU has it), windows of 3 x 3 to 15 x 15.
  const int h = 23, w = 31;
  cv::RNG rng(3);
  for (const int kind : {0, 1, 2}) {
    cv::Mat d(h, w, CV_32F), grey(h, w, CV_8U);
    rng.fill(d, cv::RNG::UNIFORM, 0.0, kind == 2 ? 400.0 : 40.0);
    if (kind == 0) d.convertTo(d, CV_8U, 0.25), d.convertTo(d, CV_32F, 4.0);
    d.setTo(0, d < (kind == 2 ? 60 : 6));  // about a sixth are holes
    rng.fill(grey, cv::RNG::UNIFORM, 0, 256);
    for (const int radius : {1, 2, 4, 7}) {
      for (const double sigma : {5.0, 30.0}) {  // 30: weights beyond a difference of 63
        const cv::Mat want = naive_weighted_median(d, grey, radius, sigma);
        for (const MedianKernel kernel : {MedianKernel::kBest, MedianKernel::kPortable}) {
          for (const int threads : {1, 2}) {
            const cv::Mat got =
                weighted_median_exact(d, grey, {radius, sigma}, threads, cv::Mat(), kernel);
            EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0)
                << "kind " << kind << ", radius " << radius << ", sigma " << sigma << ", threads "
                << threads << ", kernel " << static_cast<int>(kernel);
            EXPECT_EQ(cv::countNonZero(got > 0), cv::countNonZero(d > 0));
          }
        }
      }
    }
  }
}

TEST(WeightedMedianExact, MovesAnEdgeToTheGuidesAndLeavesHolesOut) {
  // The edge test above, grey, radius 4, the edge spread over columns 19..21 (within radius 4 a
  // pixel sees at most two ramp values of its side beside at least three of the plane's), with
  // a hole band right of the edge that must neither pull the median down nor be filled.
  const int h = 24, w = 40, edge = 20;
  cv::Mat d(h, w, CV_32F), grey(h, w, CV_8U, cv::Scalar(60));
  grey.colRange(edge, w).setTo(180);
  for (int x = 0; x < w; ++x) d.col(x).setTo(x < 19 ? 10.f : x > 21 ? 30.f : 15.f + 5.f * (x - 19));
  d.colRange(26, 28).setTo(0);
  const cv::Mat r = weighted_median_exact(d, grey, {4, 10.0}, 2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float want = x == 26 || x == 27 ? 0.f : x < edge ? 10.f : 30.f;
      ASSERT_FLOAT_EQ(r.at<float>(y, x), want) << "at (" << x << ", " << y << ")";
    }
  }
  EXPECT_EQ(
      cv::norm(weighted_median_exact(d, grey, WeightedMedianOptions::off(), 2), d, cv::NORM_INF),
      0);
  EXPECT_THROW(weighted_median_exact(d, cv::Mat(h, w, CV_8UC3), {4, 10.0}, 2), Error);
  EXPECT_THROW(weighted_median_exact(d, grey.colRange(1, w).clone(), {4, 10.0}, 2), Error);
  EXPECT_THROW(weighted_median_exact(d, grey, {4, 0.0}, 2), Error);
  EXPECT_THROW(weighted_median_exact(d, grey, {8, 10.0}, 2), Error);  // over 15 x 15
}

}  // namespace
}  // namespace tristereo
