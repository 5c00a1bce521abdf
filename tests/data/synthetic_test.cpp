#include "data/synthetic/generator.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"
#include "data/batch.h"
#include "data/data_test_util.h"
#include "data/datasets.h"
#include "test_util.h"

namespace tristereo {
namespace {

SynthOptions small_options() {
  SynthOptions o;
  o.height = 96;
  o.width = 192;
  o.seed = 5;
  return o;
}

struct WarpResiduals {
  double right, middle, unwarped;
};

WarpResiduals warp_residuals(const SyntheticSample& s, double ratio) {
  cv::Mat visible = (s.sample.disparity.valid == 1) & (s.occlusion == 0);
  visible /= 255;
  const cv::Mat& d = s.sample.disparity.value;
  const cv::Mat& left = s.sample.left;
  return {testing::mean_abs_difference(left, testing::warp_to_left(s.sample.right, d, 1), visible),
          testing::mean_abs_difference(left, testing::warp_to_left(s.sample.middle, d, 1 / ratio),
                                       visible),
          testing::mean_abs_difference(
              left, testing::warp_to_left(s.sample.right, cv::Mat::zeros(d.size(), CV_32F), 1),
              visible)};
}

TEST(Synthetic, GroundTruthWarpsRightAndMiddleOntoLeftOnVisiblePixels) {
  SynthOptions o = small_options();
  o.focal = 300;  // disparities up to ~115 px
  o.noise_sigma = 0;
  o.camera_variation = false;
  for (int64_t i = 0; i < 3; ++i) {
    const WarpResiduals w = warp_residuals(render_synthetic_sample(o, i, 2), o.ratio);
    // What is left is bilinear resampling of the texture and 8-bit quantisation.
    EXPECT_LT(w.right, 0.012) << "sample " << i;
    EXPECT_LT(w.middle, 0.012) << "sample " << i;
    EXPECT_LT(w.right, 0.25 * w.unwarped) << "sample " << i;
  }
  // With the sensor model on, the residual is at the level of noise and gain/offset.
  o.noise_sigma = 0.01;
  o.camera_variation = true;
  const WarpResiduals w = warp_residuals(render_synthetic_sample(o, 0, 2), o.ratio);
  EXPECT_LT(w.right, 0.06);
  EXPECT_GT(w.right, 0.005);
}

// A sequence: frame 0 is the independent sample 0; later frames see the same scene from a rig
// moved forward, their ground truth and occlusion still exact; standing still, only the noise
// changes.
TEST(Synthetic, ASequenceIsOneSceneSeenByARigMovingForward) {
  SynthOptions o = small_options();
  o.focal = 300;
  o.noise_sigma = 0;
  o.camera_variation = false;
  const SyntheticSample single = render_synthetic_sample(o, 0, 2);
  o.sequence = true;
  o.step = 2;
  const SyntheticSample f0 = render_synthetic_sample(o, 0, 2),
                        f2 = render_synthetic_sample(o, 2, 2);
  EXPECT_EQ(cv::norm(f0.sample.left, single.sample.left, cv::NORM_INF), 0);
  const WarpResiduals w = warp_residuals(f2, o.ratio);
  EXPECT_LT(w.right, 0.012);
  EXPECT_LT(w.middle, 0.012);
  const cv::Mat both = (f0.sample.disparity.valid != 0) & (f2.sample.disparity.valid != 0);
  ASSERT_GT(cv::countNonZero(both), o.width * o.height / 4);
  // Four metres nearer: objects' disparities grow; the ground's rows keep theirs.
  EXPECT_GT(cv::mean(f2.sample.disparity.value, both)[0],
            cv::mean(f0.sample.disparity.value, both)[0] + 0.2);
  o.step = 0;
  o.noise_sigma = 0.01;
  const SyntheticSample still0 = render_synthetic_sample(o, 0, 2),
                        still1 = render_synthetic_sample(o, 1, 2);
  EXPECT_EQ(cv::norm(still0.sample.disparity.value, still1.sample.disparity.value, cv::NORM_INF),
            0);
  EXPECT_GT(cv::norm(still0.sample.left, still1.sample.left, cv::NORM_INF), 0);
  o.step = -1;
  EXPECT_THROW(o.validate(), Error);
}

TEST(Synthetic, ObjectAndRoomScenesHaveExactGroundTruthEverywhereAndNoSky) {
  SynthOptions o = small_options();
  o.focal = 300;
  o.noise_sigma = 0;
  o.camera_variation = false;
  for (const char* family : {"objects", "room"}) {
    o.family = family;
    double hi = 0;
    for (int64_t i = 0; i < 3; ++i) {
      const SyntheticSample s = render_synthetic_sample(o, i, 2);
      const WarpResiduals w = warp_residuals(s, o.ratio);
      EXPECT_LT(w.right, 0.012) << family << " sample " << i;
      EXPECT_LT(w.middle, 0.012) << family << " sample " << i;
      // A wall closes every view: each pixel has ground truth.
      EXPECT_EQ(cv::countNonZero(s.sample.disparity.valid), o.width * o.height) << family;
      double a, b;
      cv::minMaxLoc(s.sample.disparity.value, &a, &b);
      hi = std::max(hi, b);
    }
    EXPECT_GT(hi, 20.0) << family;  // something near in three scenes
  }
  // Mixed draws the family per sample: some scenes have sky (streets), some are closed.
  o.family = "mixed";
  int with_sky = 0, closed = 0;
  for (int64_t i = 0; i < 12; ++i) {
    const cv::Mat valid = render_synthetic_sample(o, i, 2).sample.disparity.valid;
    (cv::countNonZero(valid) == o.width * o.height ? closed : with_sky) += 1;
  }
  EXPECT_GT(with_sky, 0);
  EXPECT_GT(closed, 0);
  EXPECT_EQ(SynthOptions{}.family, "street");
  o.family = "forest";
  EXPECT_THROW(o.validate(), Error);
}

// Mean |vertical| over mean |horizontal| grey gradient of the Left view: above ~1.7 only in
// shelving scenes (measured over 12 of each family at 96 x 192: shelves 1.79..4.81, the others
// at most 1.47).
double vertical_structure(const Sample& s) {
  cv::Mat grey, gx, gy;
  cv::cvtColor(s.left, grey, cv::COLOR_RGB2GRAY);
  cv::Sobel(grey, gx, CV_32F, 1, 0, 1);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 1);
  return cv::mean(cv::abs(gy))[0] / cv::mean(cv::abs(gx))[0];
}

TEST(Synthetic, FamilyAllDrawsShelvesBesideTheMixedOnes) {
  SynthOptions o = small_options();
  o.focal = 300;
  const auto banded = [&](const std::string& family) {
    o.family = family;
    int n = 0;
    for (int64_t i = 0; i < 12; ++i)
      n += vertical_structure(render_synthetic_sample(o, i, 2).sample) > 1.7;
    return n;
  };
  EXPECT_EQ(banded("shelves"), 12);
  EXPECT_EQ(banded("mixed"), 0);
  const int all = banded("all");
  EXPECT_GT(all, 0);
  EXPECT_LT(all, 12);
}

TEST(Synthetic, DisparitiesSpanNearAndFar) {
  SynthOptions o;
  o.height = 128;
  o.width = 256;
  o.focal = 491.77;  // the 512-column default focal, so that depths map as at full size
  double lo = 1e9, hi = 0, sky = 0;
  for (int64_t i = 0; i < 8; ++i) {
    const SyntheticSample s = render_synthetic_sample(o, i, 2);
    double a, b;
    cv::minMaxLoc(s.sample.disparity.value, &a, &b, nullptr, nullptr, s.sample.disparity.valid);
    lo = std::min(lo, a);
    hi = std::max(hi, b);
    sky += 1 - cv::mean(s.sample.disparity.valid)[0];
    // Invalid pixels hold 0.
    cv::Mat invalid_values = s.sample.disparity.value.clone();
    invalid_values.setTo(0.0f, s.sample.disparity.valid);
    EXPECT_EQ(cv::countNonZero(invalid_values), 0);
  }
  EXPECT_LT(lo, 1.0);    // beyond ~190 m
  EXPECT_GT(hi, 120.0);  // within ~1.6 m
  EXPECT_GT(sky, 0.0);
}

TEST(Synthetic, SameSeedGivesByteIdenticalFilesWhateverTheThreads) {
  testing::TempDir dir;
  SynthOptions o = small_options();
  o.threads = 1;
  write_synthetic_dataset(o, dir.file("a"), 3, false);
  o.threads = 2;
  write_synthetic_dataset(o, dir.file("b"), 3, false);
  o.seed = 6;
  write_synthetic_dataset(o, dir.file("c"), 3, false);
  for (const char* f : {"Left/000002.png", "Middle/000001.png", "Right/000000.png",
                        "Disparity/000002.pfm", "Occlusion/000001.png", "train.txt"}) {
    EXPECT_EQ(read_file_bytes(dir.file("a/") + f), read_file_bytes(dir.file("b/") + f)) << f;
  }
  EXPECT_NE(read_file_bytes(dir.file("a/Left/000000.png")),
            read_file_bytes(dir.file("c/Left/000000.png")));
}

TEST(Synthetic, WrittenDatasetLoadsWithTheCarlaReader) {
  testing::TempDir dir;
  SynthOptions o = small_options();
  write_synthetic_dataset(o, dir.path().string(), 5, false);
  auto train = make_carla_dataset(dir.path().string(), dir.file("train.txt"));
  auto test = make_carla_dataset(dir.path().string(), dir.file("test.txt"));
  EXPECT_EQ(train->size(), 4u);
  EXPECT_EQ(test->size(), 1u);
  const Sample s = test->get(0);
  const SyntheticSample direct = render_synthetic_sample(o, 4, 1);
  // PFM is lossless; PNG holds the 8-bit values the renderer quantised to.
  EXPECT_EQ(cv::norm(s.disparity.value, direct.sample.disparity.value, cv::NORM_INF), 0);
  EXPECT_LT(cv::norm(s.left, direct.sample.left, cv::NORM_INF), 1e-6);
  auto on_the_fly = make_synthetic_dataset(o, 5);
  EXPECT_EQ(cv::norm(on_the_fly->get(4).right, direct.sample.right, cv::NORM_INF), 0);
}

// An L-shaped rig: Top above Left sees Left's pixel d / r further down (its column), Right as in
// line; the scenes are the in-line rig's (same seed, same Left view). The shelves family too.
TEST(Synthetic, AnLShapedRigsTopViewWarpsOntoLeftAlongColumns) {
  SynthOptions o = small_options();
  o.focal = 300;
  o.noise_sigma = 0;
  o.camera_variation = false;
  const SyntheticSample in_line = render_synthetic_sample(o, 1, 2);
  o.layout = RigLayout::kLShaped;
  for (const double ratio : {2.0, 0.5}) {
    o.ratio = ratio;
    for (const char* family : {"street", "shelves"}) {
      o.family = family;
      const SyntheticSample s = render_synthetic_sample(o, 1, 2);
      ASSERT_TRUE(s.sample.l_shaped() && s.sample.middle.empty());
      if (o.family == "street") {
        EXPECT_EQ(cv::norm(s.sample.left, in_line.sample.left, cv::NORM_INF), 0);
      }
      cv::Mat visible = (s.sample.disparity.valid == 1) & (s.occlusion == 0);
      ASSERT_GT(cv::countNonZero(visible), o.width * o.height / 3) << family << " " << ratio;
      visible /= 255;
      const cv::Mat d = s.sample.disparity.value.t();
      const cv::Mat left = s.sample.left.t(), top = s.sample.top.t(), v = visible.t();
      // Along columns: Top's pixel at y + d / r, the transposed image's x - (-1 / r) d.
      const double warped =
          testing::mean_abs_difference(left, testing::warp_to_left(top, d, -1 / ratio), v);
      const double unwarped = testing::mean_abs_difference(
          left, testing::warp_to_left(top, cv::Mat::zeros(d.size(), CV_32F), 1), v);
      // Bilinear resampling of the shelves' sharp bands leaves a little more than the street's.
      EXPECT_LT(warped, 0.015) << family << " " << ratio;
      EXPECT_LT(warped, 0.25 * unwarped) << family << " " << ratio;
      EXPECT_LT(testing::mean_abs_difference(
                    s.sample.left,
                    testing::warp_to_left(s.sample.right, s.sample.disparity.value, 1), visible),
                0.015);
    }
  }
}

// A written L-shaped dataset reads back as L-shaped samples (its rig.json says so): Top in the
// batch's second slot, and a batch of two layouts refused.
TEST(Synthetic, AnLShapedDatasetReadsBackAsLShapedSamples) {
  testing::TempDir dir;
  SynthOptions o = small_options();
  o.layout = RigLayout::kLShaped;
  o.split = 1;
  write_synthetic_dataset(o, dir.file("l"), 1, false);
  o.layout = RigLayout::kInline;
  write_synthetic_dataset(o, dir.file("i"), 1, false);
  const Sample l = make_carla_dataset(dir.file("l"), dir.file("l/train.txt"))->get(0);
  const Sample i = make_carla_dataset(dir.file("i"), dir.file("i/train.txt"))->get(0);
  ASSERT_TRUE(l.l_shaped() && l.middle.empty());
  EXPECT_FALSE(i.l_shaped());
  EXPECT_EQ(cv::norm(l.left, i.left, cv::NORM_INF), 0);
  const SyntheticSample rendered = render_synthetic_sample(
      [&] {
        SynthOptions r = o;
        r.layout = RigLayout::kLShaped;
        return r;
      }(),
      0, 1);
  EXPECT_LT(cv::norm(l.top, rendered.sample.top, cv::NORM_INF), 1.0 / 255 + 1e-6);
  const Batch b = make_batch({l});
  EXPECT_TRUE(b.l_shaped);
  EXPECT_FALSE(make_batch({i}).l_shaped);
  EXPECT_NE(testing::thrown_message([&] {
              make_batch({l, i});
            }).find("two layouts"),
            std::string::npos);
}

TEST(Synthetic, BadOptionsAreRefused) {
  SynthOptions o = small_options();
  o.ratio = 0.5;
  EXPECT_THROW(o.validate(), Error);
  o.layout = RigLayout::kLShaped;  // Top may stand farther than Right
  EXPECT_NO_THROW(o.validate());
  o.ratio = 0;
  EXPECT_THROW(o.validate(), Error);
  o = small_options();
  o.family = "blinds";
  EXPECT_THROW(o.validate(), Error);
  o = small_options();
  o.width = 4;
  EXPECT_THROW(o.validate(), Error);
}

}  // namespace
}  // namespace tristereo
