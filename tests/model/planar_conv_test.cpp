#include "model/planar_conv.h"

#include <gtest/gtest.h>

#include "model/model_test_util.h"
#include "model/volume_planes.h"

namespace tristereo {
namespace {

namespace F = torch::nn::functional;

torch::Tensor random_volume(int64_t n, int64_t c, int64_t d, int64_t h, int64_t w) {
  return torch::randn({n, c, d, h, w}, torch::kFloat64).requires_grad_(true);
}

// Forward values and the gradients of input, weight and bias of `ours` against `truth` for one
// random upstream gradient, in double precision so that any difference beyond rounding shows.
template <typename Ours, typename Truth>
void expect_same_function(const torch::Tensor& x, const torch::Tensor& weight,
                          const torch::Tensor& bias, Ours ours, Truth truth) {
  const torch::Tensor y = ours(x, weight, bias), t = truth(x, weight, bias);
  ASSERT_EQ(y.sizes(), t.sizes());
  EXPECT_LT((y - t).abs().max().item<double>(), 1e-10);
  EXPECT_TRUE(y.is_contiguous(at::MemoryFormat::ChannelsLast3d));
  const torch::Tensor up = torch::randn_like(t);
  const auto g_ours = torch::autograd::grad({y}, {x, weight, bias}, {up});
  const auto g_truth = torch::autograd::grad({t}, {x, weight, bias}, {up});
  for (size_t i = 0; i < g_ours.size(); ++i) {
    EXPECT_LT((g_ours[i] - g_truth[i]).abs().max().item<double>(), 1e-10) << "gradient " << i;
  }
}

TEST(PlanarConv, DenseConvEqualsConv3d) {
  torch::manual_seed(3);
  for (const int64_t stride : {1, 2}) {
    for (const int64_t depth : {5, 6}) {  // odd and even depths, batch 2
      const auto x = random_volume(2, 4, depth, 6, 7);
      const auto w = torch::randn({5, 4, 3, 3, 3}, torch::kFloat64).requires_grad_(true);
      const auto b = torch::randn({5}, torch::kFloat64).requires_grad_(true);
      expect_same_function(
          x, w, b, [&](auto& x_, auto& w_, auto& b_) { return planar_conv3d(x_, w_, b_, stride); },
          [&](auto& x_, auto& w_, auto& b_) { return torch::conv3d(x_, w_, b_, stride, 1); });
    }
  }
}

TEST(PlanarConv, PointwiseAndDepthwiseEqualConv3d) {
  torch::manual_seed(4);
  const auto x = random_volume(2, 6, 5, 4, 9);
  const auto w1 = torch::randn({3, 6, 1, 1, 1}, torch::kFloat64).requires_grad_(true);
  const auto b1 = torch::randn({3}, torch::kFloat64).requires_grad_(true);
  expect_same_function(
      x, w1, b1, [](auto& x_, auto& w_, auto& b_) { return planar_pointwise_conv3d(x_, w_, b_); },
      [](auto& x_, auto& w_, auto& b_) { return torch::conv3d(x_, w_, b_); });
  const auto wd = torch::randn({6, 1, 3, 3, 3}, torch::kFloat64).requires_grad_(true);
  const auto bd = torch::randn({6}, torch::kFloat64).requires_grad_(true);
  expect_same_function(
      x, wd, bd, [](auto& x_, auto& w_, auto& b_) { return planar_depthwise_conv3d(x_, w_, b_); },
      [](auto& x_, auto& w_, auto& b_) { return torch::conv3d(x_, w_, b_, 1, 1, 1, 6); });
}

TEST(PlanarConv, TransposedConvEqualsConvTranspose3d) {
  torch::manual_seed(5);
  for (const int64_t depth : {3, 4}) {
    const auto x = random_volume(2, 4, depth, 5, 6);
    const auto w = torch::randn({4, 3, 3, 3, 3}, torch::kFloat64).requires_grad_(true);
    const auto b = torch::randn({3}, torch::kFloat64).requires_grad_(true);
    expect_same_function(
        x, w, b, [](auto& x_, auto& w_, auto& b_) { return planar_conv_transpose3d(x_, w_, b_); },
        [](auto& x_, auto& w_, auto& b_) {
          return F::conv_transpose3d(
              x_, w_,
              F::ConvTranspose3dFuncOptions().bias(b_).stride(2).padding(1).output_padding(1));
        });
  }
}

TEST(PlanarConv, InferenceByDepthBlocksEqualsConv3d) {
  // Without autograd the convolutions run by blocks of 8 depths: 19 depths make 3 blocks, the
  // last one partial, stride 2 makes blocks of strided taps.
  torch::manual_seed(6);
  torch::NoGradGuard no_grad;
  const auto x = torch::randn({2, 3, 19, 4, 5}, torch::kFloat64);
  const auto w = torch::randn({4, 3, 3, 3, 3}, torch::kFloat64);
  const auto b = torch::randn({4}, torch::kFloat64);
  for (const int64_t stride : {1, 2}) {
    EXPECT_LT((planar_conv3d(x, w, b, stride) - torch::conv3d(x, w, b, stride, 1))
                  .abs()
                  .max()
                  .item<double>(),
              1e-10)
        << "stride " << stride;
  }
  const auto wd = torch::randn({3, 1, 3, 3, 3}, torch::kFloat64);
  EXPECT_LT((planar_depthwise_conv3d(x, wd, b.narrow(0, 0, 3)) -
             torch::conv3d(x, wd, b.narrow(0, 0, 3), 1, 1, 1, 3))
                .abs()
                .max()
                .item<double>(),
            1e-10);
  const auto wt = torch::randn({3, 4, 3, 3, 3}, torch::kFloat64);
  const auto t = F::conv_transpose3d(
      x, wt, F::ConvTranspose3dFuncOptions().bias(b).stride(2).padding(1).output_padding(1));
  const auto ours = planar_conv_transpose3d(x, wt, b);
  ASSERT_EQ(ours.sizes(), t.sizes());
  EXPECT_LT((ours - t).abs().max().item<double>(), 1e-10);
}

// At inference the depthwise convolution runs row by row in the volume's own type: float and
// bf16 (sums in float), 32 channels (guided addition's, the unrolled rows) and 5, channels-last-3d
// volumes as the network's, against conv3d in double on the same values.
TEST(PlanarConv, InferenceDepthwiseRowsMatchConv3dInDouble) {
  torch::manual_seed(7);
  torch::NoGradGuard no_grad;
  for (const int64_t c : {32, 5}) {
    for (const auto type : {torch::kFloat32, torch::kBFloat16}) {
      const auto x =
          torch::randn({2, c, 4, 3, 6}).to(type).contiguous(at::MemoryFormat::ChannelsLast3d);
      const auto w = torch::randn({c, 1, 3, 3, 3});
      const auto b = torch::randn({c});
      const torch::Tensor ours = planar_depthwise_conv3d(x, w, b);
      EXPECT_EQ(ours.scalar_type(), type);
      EXPECT_TRUE(ours.is_contiguous(at::MemoryFormat::ChannelsLast3d));
      const torch::Tensor exact = torch::conv3d(x.to(torch::kFloat64), w.to(torch::kFloat64),
                                                b.to(torch::kFloat64), 1, 1, 1, c);
      EXPECT_TRUE(testing::within_rounding(ours, exact, 1e-5)) << c << " channels";
    }
  }
}

TEST(VolumePlanes, GatherDepthTapsReadsNeighboursAndZeroPads) {
  const auto v = torch::arange(2 * 1 * 4 * 1 * 1, torch::kFloat64).view({2, 1, 4, 1, 1});
  // Stride 2, taps -1, 0, +1: output depth d reads 2d-1, 2d, 2d+1.
  const auto p = gather_depth_taps(v, {-1, 0, 1}, 2, 2, TapOrder::kTapMajor);
  ASSERT_EQ(p.sizes(), (std::vector<int64_t>{4, 3, 1, 1}));
  const std::vector<double> expected = {0, 0, 1, 1, 2, 3, 0, 4, 5, 5, 6, 7};
  const auto got = p.reshape({-1}).contiguous();
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(got[i].item<double>(), expected[i]) << i;
  // A volume and its planes are the same memory.
  const auto cl = v.contiguous(at::MemoryFormat::ChannelsLast3d);
  EXPECT_EQ(volume_as_planes(cl).data_ptr(), cl.data_ptr());
  EXPECT_TRUE(planes_as_volume(volume_as_planes(cl), 2).equal(v));
}

}  // namespace
}  // namespace tristereo
