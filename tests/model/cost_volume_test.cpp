#include "model/cost_volume.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace tristereo {
namespace {

class CostVolumeOnPath : public ::testing::TestWithParam<KernelPath> {};

TEST_P(CostVolumeOnPath, MatchesNaiveLoop) {
  torch::manual_seed(1);
  const int64_t b = 2, c = 12, h = 3, w = 9, groups = 4, levels = 6;
  torch::Tensor ref = torch::randn({b, c, h, w}, torch::kFloat64);
  torch::Tensor tgt = torch::randn({b, c, h, w}, torch::kFloat64);
  torch::Tensor vol = groupwise_correlation_volume(ref, tgt, levels, groups, GetParam());
  // The fast path's consumers take channels-last-3d volumes.
  EXPECT_EQ(vol.is_contiguous(at::MemoryFormat::ChannelsLast3d), GetParam() == KernelPath::kFast);
  ASSERT_EQ(vol.sizes(), (std::vector<int64_t>{b, groups, levels, h, w}));
  auto r = ref.accessor<double, 4>();
  auto t = tgt.accessor<double, 4>();
  auto v = vol.accessor<double, 5>();
  const int64_t per = c / groups;
  for (int64_t n = 0; n < b; ++n)
    for (int64_t g = 0; g < groups; ++g)
      for (int64_t d = 0; d < levels; ++d)
        for (int64_t y = 0; y < h; ++y)
          for (int64_t x = 0; x < w; ++x) {
            double expected = 0;
            if (x >= d) {
              for (int64_t k = g * per; k < (g + 1) * per; ++k)
                expected += r[n][k][y][x] * t[n][k][y][x - d];
              expected /= per;
            }
            ASSERT_NEAR(v[n][g][d][y][x], expected, 1e-12)
                << "n=" << n << " g=" << g << " d=" << d << " y=" << y << " x=" << x;
          }
}

INSTANTIATE_TEST_SUITE_P(BothHalves, CostVolumeOnPath,
                         ::testing::Values(KernelPath::kReference, KernelPath::kFast),
                         [](const auto& info) {
                           return std::string(kernel_path_name(info.param));
                         });

TEST(CostVolume, LevelsBeyondWidthAreZero) {
  torch::Tensor f = torch::ones({1, 8, 2, 3});
  torch::Tensor vol = groupwise_correlation_volume(f, f, 5, 2, KernelPath::kFast);
  EXPECT_EQ(vol.select(2, 4).abs().sum().item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(vol[0][0][2][0][2].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(vol[0][0][2][0][1].item<float>(), 0.0f);
}

TEST(CostVolume, RejectsBadShapes) {
  EXPECT_THROW(groupwise_correlation_volume(torch::ones({1, 10, 2, 3}), torch::ones({1, 10, 2, 3}),
                                            2, 4, KernelPath::kFast),
               Error);
  EXPECT_THROW(groupwise_correlation_volume(torch::ones({1, 8, 2, 3}), torch::ones({1, 8, 2, 4}), 2,
                                            4, KernelPath::kFast),
               Error);
}

}  // namespace
}  // namespace tristereo
