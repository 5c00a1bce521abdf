#include "model/cost_volume.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "model/model_test_util.h"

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

// An L-shaped rig's vertical pair: the target camera above the reference sees it at y + d.
TEST_P(CostVolumeOnPath, VerticalVolumeMatchesNaiveLoopAlongColumns) {
  torch::manual_seed(2);
  const int64_t b = 1, c = 8, h = 10, w = 5, groups = 2, levels = 7;
  torch::Tensor ref = torch::randn({b, c, h, w}, torch::kFloat64);
  torch::Tensor top = torch::randn({b, c, h, w}, torch::kFloat64);
  torch::Tensor vol = vertical_correlation_volume(ref, top, levels, groups, GetParam());
  EXPECT_EQ(vol.is_contiguous(at::MemoryFormat::ChannelsLast3d), GetParam() == KernelPath::kFast);
  ASSERT_EQ(vol.sizes(), (std::vector<int64_t>{b, groups, levels, h, w}));
  auto r = ref.accessor<double, 4>();
  auto t = top.accessor<double, 4>();
  auto v = vol.accessor<double, 5>();
  const int64_t per = c / groups;
  for (int64_t g = 0; g < groups; ++g)
    for (int64_t d = 0; d < levels; ++d)
      for (int64_t y = 0; y < h; ++y)
        for (int64_t x = 0; x < w; ++x) {
          double expected = 0;
          if (y + d < h) {
            for (int64_t k = g * per; k < (g + 1) * per; ++k)
              expected += r[0][k][y][x] * t[0][k][y + d][x];
            expected /= per;
          }
          ASSERT_NEAR(v[0][g][d][y][x], expected, 1e-12)
              << "g=" << g << " d=" << d << " y=" << y << " x=" << x;
        }
}

INSTANTIATE_TEST_SUITE_P(BothHalves, CostVolumeOnPath,
                         ::testing::Values(KernelPath::kReference, KernelPath::kFast),
                         [](const auto& info) {
                           return std::string(kernel_path_name(info.param));
                         });

// The row kernel (inference: no gradient asked for) in float and bf16, channels-last features
// as the network's, the paper's 40 groups of 8 channels (the unrolled sums) and 3 of 4, against
// the operators' volume in double on the same values.
TEST(CostVolume, TheRowKernelMatchesTheOperatorsInDouble) {
  torch::manual_seed(2);
  for (const auto& [channels, groups] : {std::pair<int64_t, int64_t>{320, 40}, {12, 3}}) {
    for (const auto type : {torch::kFloat32, torch::kBFloat16}) {
      const auto features = [&] {
        return torch::randn({2, channels, 3, 11})
            .to(type)
            .contiguous(at::MemoryFormat::ChannelsLast);
      };
      const torch::Tensor ref = features(), tgt = features();
      const torch::Tensor fast =
          groupwise_correlation_volume(ref, tgt, 7, groups, KernelPath::kFast);
      EXPECT_EQ(fast.scalar_type(), type);
      EXPECT_TRUE(fast.is_contiguous(at::MemoryFormat::ChannelsLast3d));
      const torch::Tensor exact = groupwise_correlation_volume(
          ref.to(torch::kFloat64), tgt.to(torch::kFloat64), 7, groups, KernelPath::kReference);
      EXPECT_TRUE(testing::within_rounding(fast, exact, 1e-6)) << channels << " channels";
    }
  }
}

// Where a gradient is asked for (training), the operators build it, with the same values.
TEST(CostVolume, GradientsRunThroughTheOperators) {
  torch::manual_seed(3);
  torch::Tensor ref = torch::randn({1, 16, 2, 9}).requires_grad_();
  torch::Tensor tgt = torch::randn({1, 16, 2, 9}).requires_grad_();
  const torch::Tensor vol = groupwise_correlation_volume(ref, tgt, 5, 4, KernelPath::kFast);
  ASSERT_TRUE(vol.requires_grad());
  torch::Tensor without;
  {
    torch::NoGradGuard no_grad;
    without = groupwise_correlation_volume(ref, tgt, 5, 4, KernelPath::kFast);
  }
  EXPECT_LT((vol - without).abs().max().item<float>(), 1e-6);
  vol.sum().backward();
  // d(sum)/d ref[c][y][x] = the mean's share of the target values it met: sum over levels of
  // tgt[c][y][x - d] / 4.
  torch::Tensor expected = torch::zeros_like(ref);
  for (int64_t d = 0; d < 5; ++d) {
    expected.narrow(3, d, 9 - d) += tgt.detach().narrow(3, 0, 9 - d) / 4;
  }
  EXPECT_LT((ref.grad() - expected).abs().max().item<float>(), 1e-5);
}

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
