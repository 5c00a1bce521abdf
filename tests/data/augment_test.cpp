#include "data/augment.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "data/data_test_util.h"
#include "data/datasets.h"
#include "test_util.h"

namespace tristereo {
namespace {

Sample art() {
  return make_middlebury_dataset(testing::source_path("data/samples/middlebury2005"), "", 2.0)
      ->get(0);
}

double max_abs_difference(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(Augment, DefaultOptionsAreThePlainRandomCrop) {
  const Sample s = art();
  std::mt19937_64 a(5), b(5);
  const Sample plain = s.crop(random_window(s.size(), 64, 128, a));
  const Sample view = training_view(s, AugmentOptions{}, 64, 128, b);
  EXPECT_EQ(max_abs_difference(plain.left, view.left), 0);
  EXPECT_EQ(max_abs_difference(plain.right, view.right), 0);
  EXPECT_EQ(max_abs_difference(plain.disparity.value, view.disparity.value), 0);
}

TEST(Augment, RescaledGroundTruthStillExplainsTheViews) {
  const Sample half = rescale(art(), 0.5);
  EXPECT_EQ(half.left.cols, (art().left.cols + 1) / 2);
  double lo, hi;
  cv::minMaxLoc(half.disparity.value, &lo, &hi, nullptr, nullptr, half.disparity.valid);
  EXPECT_LT(hi, 61.0);  // Art's d_LR spans about 4..116 px at half size
  testing::expect_ground_truth_explains_views(half, 2.0, true);
}

TEST(Augment, SymmetricPhotometricChangesAllViewsAlikeAndStaysInRange) {
  AugmentOptions o;
  o.gain = 0.3;
  o.asymmetric = false;
  std::mt19937_64 rng(3);
  const Sample s = art();
  const Sample v = training_view(s, o, 64, 128, rng);
  for (const cv::Mat* m : {&v.left, &v.middle, &v.right}) {
    double lo, hi;
    cv::minMaxLoc(m->reshape(1), &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);
  }
  // One gain for all: left / original left equals middle / original middle where unclipped.
  std::mt19937_64 again(3);
  const Sample plain = s.crop(random_window(s.size(), 64, 128, again));
  const double gl = cv::mean(v.left)[0] / cv::mean(plain.left)[0];
  const double gm = cv::mean(v.middle)[0] / cv::mean(plain.middle)[0];
  EXPECT_NEAR(gl, gm, 0.03);
  EXPECT_GT(std::abs(gl - 1.0), 1e-4);
}

TEST(Augment, OcclusionAndShiftNeverTouchTheLeftView) {
  AugmentOptions o;
  o.occlusion = 1.0;
  o.vertical_shift = 1.0;
  const Sample s = art();
  for (uint64_t seed = 0; seed < 6; ++seed) {
    std::mt19937_64 a(seed), b(seed);
    const Sample v = training_view(s, o, 64, 128, a);
    const Sample plain = s.crop(random_window(s.size(), 64, 128, b));
    EXPECT_EQ(max_abs_difference(v.left, plain.left), 0);
    EXPECT_GT(max_abs_difference(v.middle, plain.middle) + max_abs_difference(v.right, plain.right),
              0);
  }
}

TEST(Augment, NonsenseOptionsAreRefused) {
  AugmentOptions o;
  o.scale_min = 2;
  o.scale_max = 1;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.blur = 1.5;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.gain = -0.1;
  EXPECT_THROW(o.validate(), Error);
}

}  // namespace
}  // namespace tristereo
