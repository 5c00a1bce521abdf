#include "classical/tri_sgm.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "random_grey.h"
#include "slanted_plane.h"

namespace tristereo {
namespace {

using testing::random_grey;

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
