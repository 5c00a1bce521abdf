#include "classical/tri_sgm.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include <opencv2/imgproc.hpp>

#include "classical/weighted_median.h"
#include "core/error.h"
#include "slanted_plane.h"

namespace tristereo {
namespace {

cv::Mat random_grey(int h, int w, int seed) {
  cv::Mat m(h, w, CV_8U);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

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

TEST(TriSgm, FastAggregationEqualsTheReferenceExactly) {
  std::mt19937 rng(4);
  for (const cv::Size size : {cv::Size(37, 23), cv::Size(1, 9), cv::Size(15, 1)}) {
    for (int threads : {1, 2}) {
      TriSgmOptions o;
      o.maxdisp = 24;
      o.threads = threads;
      Volume<uint8_t> cost(size.height, size.width, o.maxdisp);
      for (auto& c : cost.data) c = static_cast<uint8_t>(rng() % 127);
      const cv::Mat grey = random_grey(size.height, size.width, 9);
      const Volume<uint16_t> fast = tri_sgm_aggregate(cost, grey, o);
      o.kernel = TriSgmKernel::kReference;
      const Volume<uint16_t> reference = tri_sgm_aggregate(cost, grey, o);
      ASSERT_EQ(fast.data, reference.data) << size << " threads " << threads;
    }
  }
}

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

TEST(TriSgm, SubPixelDisparityOnASlantedPlane) {
  // d(x) = a + b x on the wide scale.
  const int h = 64, w = 160;
  const double a = 10, b = 0.04, ratio = 2;
  const testing::SlantedPlane plane(h, w, a, b, 5);
  TriSgmOptions o;
  o.maxdisp = 32;
  o.ratio = ratio;
  o.speckle_window = 0;
  const TriSgmResult r = tri_sgm(plane.view(0), plane.view(1 / ratio), plane.view(1), o);
  double sum = 0, sum_int = 0;
  int n = 0;
  for (int y = 8; y < h - 8; ++y)
    for (int x = 30; x < w - 8; ++x) {
      const float d = r.disparity.at<float>(y, x);
      if (d <= 0) continue;
      const double truth = plane.disparity(x);
      sum += std::abs(d - truth);
      sum_int += std::abs(std::round(d) - truth);
      ++n;
    }
  ASSERT_GT(n, 0.8 * (h - 16) * (w - 38));
  EXPECT_LT(sum / n, 0.25);         // sub-pixel
  EXPECT_LT(sum / n, sum_int / n);  // and better than the integer winner
}

// Two textured fronto-parallel layers, truth by construction: a background at disparity 8
// (wide scale) and a square in front at 24; the Left pixels of the background that the square
// hides from a view form that view's occluded band.
struct LayeredScene {
  cv::Mat left, middle, right, disparity, occluded_in_right;
};

LayeredScene layered_scene(double ratio) {
  const int h = 80, w = 200, x0 = 100, x1 = 140, y0 = 20, y1 = 60;
  const double back = 8, front = 24;
  cv::Mat coarse_b(h / 2 + 4, w / 2 + 20, CV_32F), coarse_f(h / 2 + 4, w / 2 + 20, CV_32F);
  cv::RNG(6).fill(coarse_b, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::RNG(7).fill(coarse_f, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat tb, tf;
  cv::resize(coarse_b, tb, cv::Size(), 2, 2, cv::INTER_CUBIC);
  cv::resize(coarse_f, tf, cv::Size(), 2, 2, cv::INTER_CUBIC);
  // A view at baseline share s: the square, moved by s * front, hides the background. The
  // textures are sampled linearly: at r = 3 the middle view's shifts are fractional (8 / 3), and
  // sampling the nearest texel would shift it by 2 px instead.
  auto sample = [](const cv::Mat& t, int y, double x) {
    const int i = static_cast<int>(std::floor(x));
    const double f = x - i;
    return static_cast<float>((1 - f) * t.at<float>(y, i) + f * t.at<float>(y, i + 1));
  };
  auto view = [&](double share) {
    cv::Mat v(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double xf = x + share * front;  // the Left x the square would show here
        const bool square = y >= y0 && y < y1 && xf >= x0 && xf < x1;
        v.at<float>(y, x) = square ? sample(tf, y, xf) : sample(tb, y, x + share * back);
      }
    cv::Mat rgb;
    cv::cvtColor(v, rgb, cv::COLOR_GRAY2RGB);
    return rgb;
  };
  LayeredScene sc;
  sc.left = view(0);
  sc.middle = view(1 / ratio);
  sc.right = view(1);
  sc.disparity = cv::Mat(h, w, CV_32F, cv::Scalar(back));
  sc.disparity(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(front);
  sc.occluded_in_right = cv::Mat::zeros(h, w, CV_8U);
  sc.occluded_in_right(
        cv::Rect(x0 - static_cast<int>(front - back), y0, static_cast<int>(front - back), y1 - y0))
      .setTo(1);
  return sc;
}

TEST(TriSgm, ConsistencyCheckRemovesTheOccludedBand) {
  const LayeredScene sc = layered_scene(2.0);
  TriSgmOptions o;
  o.maxdisp = 32;
  o.views = TriSgmViews::kWide;
  o.speckle_window = 0;
  const cv::Mat d = tri_sgm(sc.left, cv::Mat(), sc.right, o).disparity;
  const cv::Mat inner = cv::Mat::zeros(d.size(), CV_8U);
  inner(cv::Rect(40, 8, 150, 64)).setTo(1);  // away from the image borders
  const cv::Mat band = sc.occluded_in_right & inner, seen = (sc.occluded_in_right == 0) & inner;
  const cv::Mat removed = d <= 0;
  const double band_removed = cv::countNonZero(removed & band) / double(cv::countNonZero(band));
  const double seen_removed = cv::countNonZero(removed & seen) / double(cv::countNonZero(seen));
  EXPECT_GT(band_removed, 0.6);
  EXPECT_LT(seen_removed, 0.1);
  // Without the check the band is matched (wrongly) instead of removed.
  o.lr_max_diff = -1;
  const cv::Mat unchecked = tri_sgm(sc.left, cv::Mat(), sc.right, o).disparity;
  EXPECT_LT(cv::countNonZero((unchecked <= 0) & band) / double(cv::countNonZero(band)), 0.3);
}

TEST(TriSgm, AnyRatioWorksAndAtTwoThreeViewsBeatEitherPair) {
  for (double ratio : {3.0, 2.0, 1.0}) {
    const LayeredScene sc = layered_scene(ratio);
    const cv::Mat inner = cv::Mat::zeros(sc.disparity.size(), CV_8U);
    inner(cv::Rect(40, 8, 150, 64)).setTo(1);
    double epe[3];
    const TriSgmViews views[3] = {TriSgmViews::kBoth, TriSgmViews::kWide, TriSgmViews::kNarrow};
    for (int v = 0; v < 3; ++v) {
      TriSgmOptions o;
      o.maxdisp = 32;
      o.ratio = ratio;
      o.views = views[v];
      o.fill = true;
      const cv::Mat d = tri_sgm(sc.left, sc.middle, sc.right, o).disparity;
      cv::Mat err;
      cv::absdiff(d, sc.disparity, err);
      epe[v] = cv::mean(err, inner)[0];
    }
    EXPECT_LT(epe[0], 0.5) << "r " << ratio << ": " << epe[0] << " " << epe[1] << " " << epe[2];
    // On this well-textured scene each pair alone is good already; at r = 2 the sum still wins
    // (the real sets' ambiguities are where it pays: docs/training.md).
    if (ratio == 2.0) {
      EXPECT_LE(epe[0], std::min(epe[1], epe[2]) + 0.02)
          << "r " << ratio << ": " << epe[0] << " " << epe[1] << " " << epe[2];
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

TEST(TriSgm, BadOptionsAreRefused) {
  TriSgmOptions o;
  o.ratio = 0.5;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.p2 = 1;
  EXPECT_THROW(o.validate(), Error);
  EXPECT_THROW(parse_tri_sgm_views("all"), Error);
  const TriSgmImages im{random_grey(8, 8, 1), random_grey(8, 9, 2), random_grey(8, 8, 3)};
  EXPECT_THROW(tri_sgm_cost(im, {}), Error);
  TriSgmOptions bad;
  bad.intensity_weight = -1;
  EXPECT_THROW(bad.validate(), Error);
  bad.intensity_weight = 1;
  bad.intensity_cap = 0;
  EXPECT_THROW(bad.validate(), Error);
  bad = {};
  bad.gradient_weight = 17;
  EXPECT_THROW(bad.validate(), Error);
  bad.gradient_weight = 1;
  bad.gradient_cap = 256;
  EXPECT_THROW(bad.validate(), Error);
  bad = {};
  bad.median = 4;  // weighted: odd 3..15
  EXPECT_THROW(bad.validate(), Error);
  bad.median = 17;
  EXPECT_THROW(bad.validate(), Error);
  bad.median = 7;
  EXPECT_NO_THROW(bad.validate());
  bad.median_sigma = 0;  // plain: 3 or 5
  EXPECT_THROW(bad.validate(), Error);
  bad.median = 5;
  EXPECT_NO_THROW(bad.validate());
  bad.median_sigma = -1;
  EXPECT_THROW(bad.validate(), Error);
  bad = {};
  bad.median_span = -1;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace tristereo
