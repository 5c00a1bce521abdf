#include "data/augment.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "data/data_test_util.h"
#include "data/datasets.h"
#include "data/synthetic/generator.h"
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

// The mean of each row (or each column, `rows` false): what a shift along the other axis keeps.
cv::Mat profile(const cv::Mat& view, bool rows) {
  cv::Mat grey, out;
  cv::cvtColor(view, grey, cv::COLOR_RGB2GRAY);
  cv::reduce(grey, out, rows ? 1 : 0, cv::REDUCE_AVG);
  return out;
}

TEST(Augment, AnLShapedRigsTopIsRescaledAndShiftedAcrossItsEpipolarLines) {
  SynthOptions o;
  o.layout = RigLayout::kLShaped;
  o.family = "objects";
  o.height = 96;
  o.width = 128;
  const Sample s = render_synthetic_sample(o, 0, 2).sample;
  const Sample half = rescale(s, 0.5);
  ASSERT_EQ(half.top.size(), half.left.size());
  EXPECT_TRUE(half.middle.empty());
  testing::expect_ground_truth_explains_top(half, o.ratio);

  AugmentOptions shift;
  shift.vertical_shift = 1.0;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    std::mt19937_64 a(seed), b(seed);
    const Sample v = training_view(s, shift, 64, 96, a);
    const Sample plain = s.crop(random_window(s.size(), 64, 96, b));
    EXPECT_EQ(max_abs_difference(v.left, plain.left), 0);
    // Moved along its rows: each row's mean nearly kept, the columns' means changed.
    const double along_rows = max_abs_difference(profile(v.top, true), profile(plain.top, true));
    const double along_columns =
        max_abs_difference(profile(v.top, false), profile(plain.top, false));
    EXPECT_LT(along_rows, 0.5 * along_columns) << seed;
  }
  AugmentOptions occlude;
  occlude.occlusion = 1.0;
  bool top_occluded = false;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    std::mt19937_64 a(seed), b(seed);
    const Sample v = training_view(s, occlude, 64, 96, a);
    top_occluded |= max_abs_difference(v.top, s.crop(random_window(s.size(), 64, 96, b)).top) > 0;
  }
  EXPECT_TRUE(top_occluded);
}

// 64 x 256: random texture in columns [0, 128), one flat grey in [128, 256); ground truth
// valid everywhere but the top row.
Sample half_blank() {
  Sample s;
  s.left = cv::Mat(64, 256, CV_32FC3, cv::Scalar::all(0.5));
  cv::RNG rng(7);
  cv::Mat texture = s.left.colRange(0, 128);
  rng.fill(texture, cv::RNG::UNIFORM, 0.0, 1.0);
  s.middle = s.left.clone();
  s.right = s.left.clone();
  s.disparity.value = cv::Mat(64, 256, CV_32F, cv::Scalar(4));
  s.disparity.valid = cv::Mat(64, 256, CV_8U, cv::Scalar(1));
  s.disparity.valid.row(0).setTo(0);
  return s;
}

TEST(Augment, BlankPixelsAreTheFlatOnesWithGroundTruth) {
  const cv::Mat blank = blank_pixels(half_blank());
  ASSERT_EQ(blank.type(), CV_8U);
  EXPECT_EQ(cv::countNonZero(blank.colRange(0, 120)), 0);                   // textured
  EXPECT_EQ(cv::countNonZero(blank(cv::Rect(136, 1, 120, 63))), 120 * 63);  // flat, valid
  EXPECT_EQ(cv::countNonZero(blank.row(0)), 0);                             // no ground truth
  double hi;
  cv::minMaxLoc(blank, nullptr, &hi);
  EXPECT_EQ(hi, 1.0);
}

TEST(Augment, TheChosenWindowHoldsTheMostOfTheMaskAmongTheSameDraws) {
  const cv::Mat mask = blank_pixels(half_blank());
  for (uint64_t seed = 0; seed < 10; ++seed) {
    std::mt19937_64 a(seed), b(seed);
    const cv::Rect chosen = window_with_most(mask, 5, 32, 48, a);
    int most = -1;
    for (int i = 0; i < 5; ++i) {  // the same windows, counted pixel by pixel
      const cv::Rect w = random_window(mask.size(), 32, 48, b);
      int n = 0;
      for (int y = w.y; y < w.y + w.height; ++y) {
        for (int x = w.x; x < w.x + w.width; ++x) n += mask.at<uint8_t>(y, x);
      }
      most = std::max(most, n);
    }
    EXPECT_EQ(cv::countNonZero(mask(chosen)), most) << "seed " << seed;
  }
}

TEST(Augment, BlankCropsFavourTheBlankHalf) {
  const Sample s = half_blank();
  auto blank_share = [&](double p) {
    AugmentOptions o;
    o.blank_crops = p;
    double share = 0;
    for (uint64_t seed = 0; seed < 40; ++seed) {
      std::mt19937_64 rng(seed);
      const Sample v = training_view(s, o, 64, 64, rng);
      share += cv::mean(blank_pixels(v))[0] / 40;
    }
    return share;
  };
  const double uniform = blank_share(0), favoured = blank_share(1);
  EXPECT_LT(uniform, 0.7);
  EXPECT_GT(favoured, 0.85);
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
  o = {};
  o.blank_crops = 1.5;
  EXPECT_THROW(o.validate(), Error);
}

}  // namespace
}  // namespace tristereo
