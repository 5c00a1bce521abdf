#include "metrics/temporal_flicker.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tristereo {
namespace {

// Against a loop over pixels: two frames whose truth moves and whose valid pixels differ.
TEST(TemporalFlicker, EqualsAPixelLoopOverThePixelsScoredInBothFrames) {
  torch::manual_seed(3);
  const double maxdisp = 40;
  const torch::Tensor g0 = torch::rand({12, 17}) * 50, g1 = g0 + torch::rand({12, 17});
  const torch::Tensor p0 = g0 + torch::randn({12, 17}) * 2, p1 = g1 + torch::randn({12, 17}) * 2;
  const torch::Tensor v0 = torch::rand({12, 17}) > 0.2, v1 = torch::rand({12, 17}) > 0.3;
  const FlickerSums s =
      measure_flicker(scored_error(p0, g0, v0, maxdisp), scored_error(p1, g1, v1, maxdisp));
  int64_t pixels = 0, over = 0;
  double sum = 0;
  for (int y = 0; y < 12; ++y) {
    for (int x = 0; x < 17; ++x) {
      auto scored = [&](const torch::Tensor& g, const torch::Tensor& v) {
        const double d = g[y][x].item<double>();
        return v[y][x].item<bool>() && d > 0 && d < maxdisp;
      };
      if (!scored(g0, v0) || !scored(g1, v1)) continue;
      const double e0 = p0[y][x].item<double>() - g0[y][x].item<double>();
      const double e1 = p1[y][x].item<double>() - g1[y][x].item<double>();
      ++pixels;
      sum += std::abs(e1 - e0);
      over += std::abs(e1 - e0) > 1.0;
    }
  }
  ASSERT_GT(pixels, 50);
  EXPECT_EQ(s.pixels, pixels);
  EXPECT_NEAR(s.abs_change, sum, 1e-4);
  EXPECT_EQ(s.over_1px, over);
  const Flicker f = finalize(s);
  EXPECT_NEAR(f.mean, sum / pixels, 1e-6);
  EXPECT_NEAR(f.over_1px, 100.0 * over / pixels, 1e-9);
}

// An estimate that follows the truth exactly, however the truth moves, does not flicker; one
// that alternates by 2 px on a still scene flickers by 2 px on every pixel.
TEST(TemporalFlicker, FollowingTheTruthIsNoFlickerAndAlternatingIs) {
  const torch::Tensor g0 = torch::full({4, 5}, 10.0), g1 = torch::full({4, 5}, 13.0);
  const torch::Tensor valid = torch::ones({4, 5}, torch::kBool);
  FlickerSums s =
      measure_flicker(scored_error(g0 + 0.5, g0, valid, 64), scored_error(g1 + 0.5, g1, valid, 64));
  EXPECT_EQ(s.pixels, 20);
  EXPECT_DOUBLE_EQ(finalize(s).mean, 0.0);
  s = measure_flicker(scored_error(g0 + 1, g0, valid, 64), scored_error(g0 - 1, g0, valid, 64));
  EXPECT_DOUBLE_EQ(finalize(s).mean, 2.0);
  EXPECT_DOUBLE_EQ(finalize(s).over_1px, 100.0);
  EXPECT_EQ(finalize(FlickerSums{}).pixels, 0);
}

}  // namespace
}  // namespace tristereo
