#include "model/guided_volume.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"

namespace tristereo {
namespace {

// Hints with holes, a value per block by hand: the block mean of the positive values.
TEST(GuidedVolume, HintsAreTheMeanOfEachBlocksHintsInLevels) {
  torch::manual_seed(3);
  const int64_t b = 2, h = 8, w = 12, f = 4;
  torch::Tensor hints = torch::rand({b, h, w}, torch::kFloat64) * 60;
  hints.masked_fill_(torch::rand({b, h, w}, torch::kFloat64) < 0.6, 0.0);
  hints[0].narrow(0, 0, 4).narrow(1, 0, 4).fill_(0.0);  // a block without hints
  hints[1][5][7] = -3.0;                                // negative: no hint
  hints[1][6][2] = std::nan("");                        // NaN: no hint
  const VolumeHints v = volume_hints(hints, f);
  ASSERT_EQ(v.level.sizes(), (std::vector<int64_t>{b, h / f, w / f}));
  auto a = hints.accessor<double, 3>();
  for (int64_t n = 0; n < b; ++n)
    for (int64_t by = 0; by < h / f; ++by)
      for (int64_t bx = 0; bx < w / f; ++bx) {
        double sum = 0;
        int count = 0;
        for (int64_t y = by * f; y < (by + 1) * f; ++y)
          for (int64_t x = bx * f; x < (bx + 1) * f; ++x)
            if (a[n][y][x] > 0) sum += a[n][y][x], ++count;
        EXPECT_EQ(v.valid[n][by][bx].item<float>(), count > 0 ? 1.f : 0.f);
        EXPECT_NEAR(v.level[n][by][bx].item<float>(), count ? sum / count / f : 0.0, 1e-4)
            << n << " " << by << " " << bx;
      }
  EXPECT_EQ(v.valid[0][0][0].item<float>(), 0.f);
}

TEST(GuidedVolume, VolumeIsModulatedByTheGaussianAroundEachHint) {
  torch::manual_seed(4);
  const int64_t b = 1, c = 3, d = 10, h = 2, w = 3;
  const torch::Tensor volume = torch::randn({b, c, d, h, w}, torch::kFloat64);
  VolumeHints hints;
  hints.level = torch::tensor({2.3, 0.0, 7.9, 4.0, 0.0, 9.5}, torch::kFloat64).view({b, h, w});
  hints.valid = torch::tensor({1.0, 0.0, 1.0, 1.0, 0.0, 1.0}, torch::kFloat64).view({b, h, w});
  const GuideOptions o{10.0, 1.5};
  const torch::Tensor out = guide_volume(volume, hints, o);
  auto vin = volume.accessor<double, 5>();
  auto vout = out.accessor<double, 5>();
  for (int64_t k = 0; k < c; ++k)
    for (int64_t l = 0; l < d; ++l)
      for (int64_t y = 0; y < h; ++y)
        for (int64_t x = 0; x < w; ++x) {
          const double v = hints.valid[0][y][x].item<double>();
          const double hv = hints.level[0][y][x].item<double>();
          const double g = std::exp(-(l - hv) * (l - hv) / (2 * o.width * o.width));
          const double weight = 1 - v + v * o.peak * g;
          ASSERT_NEAR(vout[0][k][l][y][x], vin[0][k][l][y][x] * weight, 1e-12);
        }
}

TEST(GuidedVolume, KeepsTheVolumesMemoryFormatAndNoHintsIsTheVolumeItself) {
  const torch::Tensor volume =
      torch::randn({1, 4, 6, 2, 5}).contiguous(at::MemoryFormat::ChannelsLast3d);
  const VolumeHints hints = volume_hints(torch::full({1, 8, 20}, 9.0f));
  const torch::Tensor out = guide_volume(volume, hints, {});
  EXPECT_TRUE(out.is_contiguous(at::MemoryFormat::ChannelsLast3d));
  EXPECT_TRUE(guide_volume(volume, VolumeHints{}, {}).is_same(volume));
  // All-zero hints: weight 1 everywhere, the volume's values.
  const torch::Tensor none = guide_volume(volume, volume_hints(torch::zeros({1, 8, 20})), {});
  EXPECT_TRUE(torch::equal(none, volume));
}

TEST(GuidedVolume, BadInputsAreErrorsThatSayWhat) {
  EXPECT_THROW(volume_hints(torch::zeros({1, 6, 8})), Error);  // 6 rows: not blocks of 4
  EXPECT_THROW(volume_hints(torch::zeros({6, 8})), Error);
  const VolumeHints hints = volume_hints(torch::zeros({1, 8, 8}));
  EXPECT_THROW(guide_volume(torch::zeros({1, 2, 4, 3, 2}), hints, {}), Error);
  EXPECT_THROW((GuideOptions{0.5, 1}.validate()), Error);
  EXPECT_THROW((GuideOptions{10, 0}.validate()), Error);
  EXPECT_THROW((GuideOptions{10, std::nan("")}.validate()), Error);
}

}  // namespace
}  // namespace tristereo
