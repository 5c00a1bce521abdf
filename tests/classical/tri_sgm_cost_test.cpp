#include "classical/tri_sgm.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "random_grey.h"

namespace tristereo {
namespace {

using testing::random_grey;

// The census of one pixel straight from its definition.
uint64_t naive_census(const cv::Mat& g, int y, int x) {
  auto at = [&](int yy, int xx) {
    return g.at<uint8_t>(std::clamp(yy, 0, g.rows - 1), std::clamp(xx, 0, g.cols - 1));
  };
  uint64_t bits = 0;
  for (int dy = -3; dy <= 3; ++dy)
    for (int dx = -4; dx <= 4; ++dx) {
      if (dx == 0 && dy == 0) continue;
      bits = (bits << 1) | (at(y + dy, x + dx) < at(y, x) ? 1u : 0u);
    }
  return bits;
}

// Birchfield-Tomasi's dissimilarity from its definition, in floating point: the distance of each
// value to the other row's values within +-1/2 px (linear interpolation), the smaller one.
int naive_bt(const cv::Mat& a, int xa, const cv::Mat& b, int xb, int y) {
  auto interval = [&](const cv::Mat& m, int x, double& lo, double& hi) {
    const double v = m.at<uint8_t>(y, x);
    const double l = x > 0 ? 0.5 * (v + m.at<uint8_t>(y, x - 1)) : v;
    const double r = x + 1 < m.cols ? 0.5 * (v + m.at<uint8_t>(y, x + 1)) : v;
    lo = std::min({v, l, r});
    hi = std::max({v, l, r});
  };
  double alo, ahi, blo, bhi;
  interval(a, xa, alo, ahi);
  interval(b, xb, blo, bhi);
  const double va = a.at<uint8_t>(y, xa), vb = b.at<uint8_t>(y, xb);
  const double ab = std::max({0.0, va - bhi, blo - va}), ba = std::max({0.0, vb - ahi, alo - vb});
  return static_cast<int>(std::floor(std::min(ab, ba) + 0.5));
}

TEST(TriSgm, BirchfieldTomasiIsTheDistanceToTheInterpolatedInterval) {
  const cv::Mat a = random_grey(1, 30, 7), b = random_grey(1, 30, 8);
  for (int xa = 0; xa < 30; ++xa)
    for (int xb = 0; xb < 30; ++xb)
      ASSERT_EQ(birchfield_tomasi(a.ptr<uint8_t>(0), xa, 30, b.ptr<uint8_t>(0), xb, 30),
                naive_bt(a, xa, b, xb, 0))
          << xa << " " << xb;
  // A ramp shifted by half a pixel matches (sampling insensitivity); a step does not.
  const uint8_t ramp[4] = {0, 20, 40, 60}, half[4] = {10, 30, 50, 70};
  EXPECT_EQ(birchfield_tomasi(ramp, 1, 4, half, 1, 4), 0);
  EXPECT_EQ(birchfield_tomasi(ramp, 1, 4, half, 2, 4), 20);
}

// The gradient term's image from the definition: the 3 x 3 Sobel derivative along x (borders
// replicated), clipped to +-63, plus 63.
cv::Mat naive_gradient(const cv::Mat& g) {
  auto at = [&](int y, int x) {
    return static_cast<int>(
        g.at<uint8_t>(std::clamp(y, 0, g.rows - 1), std::clamp(x, 0, g.cols - 1)));
  };
  cv::Mat out(g.size(), CV_8U);
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) {
      int s = 0;
      for (int dy = -1; dy <= 1; ++dy)
        s += (dy == 0 ? 2 : 1) * (at(y + dy, x + 1) - at(y + dy, x - 1));
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(std::clamp(s, -63, 63) + 63);
    }
  return out;
}

TEST(TriSgm, HorizontalGradientIsTheClippedSobelDerivative) {
  const cv::Mat g = random_grey(9, 23, 4);
  EXPECT_EQ(cv::countNonZero(horizontal_gradient(g) != naive_gradient(g)), 0);
  // A ramp of 2 grey levels per pixel: 8 per pixel inside, 4 at the replicated borders.
  cv::Mat ramp(3, 6, CV_8U);
  for (int x = 0; x < 6; ++x) ramp.col(x).setTo(2 * x);
  const cv::Mat r = horizontal_gradient(ramp);
  EXPECT_EQ(r.at<uint8_t>(1, 0), 63 + 8);
  EXPECT_EQ(r.at<uint8_t>(1, 3), 63 + 16);
}

TEST(TriSgm, CostIsTheCensusDistanceOfBothPairsAtDAndDOverR) {
  const std::pair<double, double> term_weights[] = {{0.0, 0.0}, {0.5, 0.0}, {0.0, 2.0}, {3.0, 1.0}};
  for (const auto& [weight, gradient_weight] : term_weights)
    for (double ratio : {2.0, 3.0, 1.5}) {
      const TriSgmImages im{random_grey(12, 40, 1), random_grey(12, 40, 2), random_grey(12, 40, 3)};
      TriSgmOptions o;
      o.maxdisp = 16;
      o.ratio = ratio;
      o.intensity_weight = weight;
      o.gradient_weight = gradient_weight;
      const int w16 = static_cast<int>(std::lround(16 * weight)),
                g16 = static_cast<int>(std::lround(16 * gradient_weight));
      const cv::Mat gl = naive_gradient(im.left), gm = naive_gradient(im.middle),
                    gr = naive_gradient(im.right);
      const Volume<uint8_t> cost = tri_sgm_cost(im, o);
      for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 40; ++x)
          for (int d = 0; d < 16; ++d) {
            const uint64_t l = naive_census(im.left, y, x);
            auto pair = [&](const cv::Mat& other, const cv::Mat& other_gradient, int s) {
              if (x - s < 0) return -1;
              int c = __builtin_popcountll(l ^ naive_census(other, y, x - s));
              if (w16 > 0) {
                c = pair_cost(c, naive_bt(im.left, x, other, x - s, y), w16, o.intensity_cap);
              }
              if (g16 > 0) {
                c = pair_cost(c, naive_bt(gl, x, other_gradient, x - s, y), g16, o.gradient_cap);
              }
              return c;
            };
            const int wide = pair(im.right, gr, d);
            const double q = d / ratio;
            const int k = static_cast<int>(std::floor(q));
            int frac = static_cast<int>(std::lround((q - k) * 256));
            int k0 = k;
            if (frac == 256) ++k0, frac = 0;
            auto h = [&](int s) { return pair(im.middle, gm, std::max(s, 0)); };
            int narrow = -1;
            if (h(k0) >= 0 && (frac == 0 || h(k0 + 1) >= 0)) {
              narrow = interpolate_cost(h(k0 - 1), h(k0), h(k0 + 1), h(k0 + 2), frac,
                                        cubic_weights(frac));
            }
            ASSERT_EQ(cost.at(y, x)[d], combine_pair_costs(wide, narrow, o.views, 8))
                << "weights " << weight << ", " << gradient_weight << " r " << ratio << " at " << x
                << "," << y << " d " << d;
          }
    }
  // The interpolation: Catmull-Rom's weights; a cost curve's minimum between whole shifts is
  // kept (linear interpolation would put it at 12); linear where a neighbour is unknown.
  const CubicWeights half = cubic_weights(128);
  EXPECT_EQ(half.m, -64);
  EXPECT_EQ(half.a, 576);
  EXPECT_EQ(interpolate_cost(20, 12, 12, 20, 128, half), 11);
  EXPECT_EQ(interpolate_cost(-1, 12, 20, 30, 128, half), 16);
  EXPECT_EQ(interpolate_cost(5, 12, 20, 30, 0, half), 12);
  for (int f : {0, 1, 77, 128, 255}) {
    const CubicWeights cw = cubic_weights(f);
    EXPECT_EQ(cw.m + cw.a + cw.b + cw.c, 1024) << f;
  }
  // The pair cost: census plus the truncated, weighted intensity term, capped at 63.
  EXPECT_EQ(pair_cost(10, 4, 8, 16), 12);
  EXPECT_EQ(pair_cost(10, 100, 8, 16), 18);
  EXPECT_EQ(pair_cost(60, 16, 16, 16), 63);
  // The combination: the sum, or the better pair alone where the other is far worse (occluded).
  EXPECT_EQ(combine_pair_costs(10, 12, TriSgmViews::kBoth, 8), 22);
  EXPECT_EQ(combine_pair_costs(50, 4, TriSgmViews::kBoth, 8), 16);
  EXPECT_EQ(combine_pair_costs(-1, 4, TriSgmViews::kBoth, 8), 16);  // R cannot see: M alone
  EXPECT_EQ(combine_pair_costs(-1, -1, TriSgmViews::kBoth, 8), 126);
  EXPECT_EQ(combine_pair_costs(7, 30, TriSgmViews::kWide, 8), 14);
}
}  // namespace
}  // namespace tristereo
