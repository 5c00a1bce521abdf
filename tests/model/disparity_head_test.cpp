#include "model/disparity_head.h"

#include <gtest/gtest.h>

#include "model/tristereo_net.h"

namespace tristereo {
namespace {

namespace F = torch::nn::functional;

TEST(DisparityHead, FastRegressionEqualsTheReferenceWithItsGradient) {
  torch::manual_seed(3);
  const int64_t maxdisp = 48, height = 20, width = 28;
  const torch::Tensor cost = 3 * torch::randn({2, 1, maxdisp / 4, 5, 7}, torch::kFloat64);
  const torch::Tensor a = cost.clone().requires_grad_(), b = cost.clone().requires_grad_();
  const torch::Tensor want = regress_disparity_reference(a, maxdisp, height, width);
  const torch::Tensor got = regress_disparity_fast(b, maxdisp, height, width);
  ASSERT_EQ(got.sizes(), want.sizes());
  EXPECT_LT((got - want).abs().max().item<double>(), 1e-10);
  const torch::Tensor weights = torch::randn_like(want);
  (want * weights).sum().backward();
  (got * weights).sum().backward();
  EXPECT_LT((b.grad() - a.grad()).abs().max().item<double>(), 1e-10);
}

// The definitions' distribution: the full trilinear volume's softmax over disparity, in double,
// B x maxdisp x H x W.
torch::Tensor full_distribution(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                int64_t width) {
  const torch::Tensor up = F::interpolate(cost.to(torch::kFloat64),
                                          F::InterpolateFuncOptions()
                                              .size(std::vector<int64_t>{maxdisp, height, width})
                                              .mode(torch::kTrilinear)
                                              .align_corners(false));
  return torch::softmax(up.squeeze(1), 1);
}

TEST(DisparityHead, ConfidenceIsTheProbabilityMassNearTheEstimate) {
  torch::manual_seed(4);
  const int64_t maxdisp = 32, height = 12, width = 20;
  const torch::Tensor cost = 3 * torch::randn({2, 1, maxdisp / 4, 3, 5});
  const torch::Tensor disparity =
      regress_disparity(cost, maxdisp, height, width, KernelPath::kFast);
  for (double radius : {1.0, 2.5}) {
    const torch::Tensor got = disparity_confidence(cost, disparity, maxdisp, radius);
    const torch::Tensor prob = full_distribution(cost, maxdisp, height, width);
    const torch::Tensor levels = torch::arange(maxdisp, torch::kFloat64).view({1, maxdisp, 1, 1});
    const torch::Tensor near =
        ((levels - disparity.to(torch::kFloat64).unsqueeze(1)).abs() <= radius);
    const torch::Tensor want = (prob * near).sum(1);
    EXPECT_LT((got.to(torch::kFloat64) - want).abs().max().item<double>(), 1e-5) << radius;
    EXPECT_GE(got.min().item<double>(), 0.0);
    EXPECT_LE(got.max().item<double>(), 1.0 + 1e-6);
  }
}

TEST(DisparityHead, EstimateNearTheModeIsTheWindowedMeanOfTheDistribution) {
  torch::manual_seed(6);
  const int64_t maxdisp = 32, height = 12, width = 20;
  const torch::Tensor cost = 3 * torch::randn({2, 1, maxdisp / 4, 3, 5});
  const torch::Tensor prob = full_distribution(cost, maxdisp, height, width);
  const torch::Tensor levels = torch::arange(maxdisp, torch::kFloat64).view({1, maxdisp, 1, 1});
  const torch::Tensor mode = prob.argmax(1, true).to(torch::kFloat64);
  for (double radius : {0.5, 3.0, 8.0}) {
    const torch::Tensor near = prob * ((levels - mode).abs() <= radius);
    const torch::Tensor want = (near * levels).sum(1) / near.sum(1);
    const torch::Tensor got = disparity_near_mode(cost, maxdisp, height, width, radius);
    EXPECT_LT((got.to(torch::kFloat64) - want).abs().max().item<double>(), 1e-4) << radius;
  }
  // Below one level: the mode itself; over the whole range: the soft-argmin.
  EXPECT_LT(
      (disparity_near_mode(cost, maxdisp, height, width, 0.5).to(torch::kFloat64) - mode.squeeze(1))
          .abs()
          .max()
          .item<double>(),
      1e-5);
  EXPECT_LT((disparity_near_mode(cost, maxdisp, height, width, maxdisp) -
             regress_disparity(cost, maxdisp, height, width, KernelPath::kFast))
                .abs()
                .max()
                .item<double>(),
            1e-4);
  // Two modes, 0.6 of the mass at level 4 and 0.4 at 24: the mean falls between them (12), the
  // estimate near the mode on the stronger one.
  torch::Tensor two = torch::full({1, 1, maxdisp / 4, 1, 1}, -30.0);
  two.index_put_({0, 0, 1, 0, 0}, std::log(0.6));
  two.index_put_({0, 0, 6, 0, 0}, std::log(0.4));
  const double mean = regress_disparity(two, maxdisp, 1, 1, KernelPath::kFast).item<double>();
  const double near = disparity_near_mode(two, maxdisp, 1, 1, 8.0).item<double>();
  EXPECT_GT(mean, 9.0);
  EXPECT_LT(near, 6.5);
}

// The one-pass estimate and confidence are the two functions' own, bit for bit in float32 (the
// same softmax of the same blocks) and in float64.
TEST(DisparityHead, NearModeWithConfidenceInOnePassEqualsTheTwo) {
  torch::manual_seed(8);
  const int64_t maxdisp = 32, height = 12, width = 20;
  for (const auto type : {torch::kFloat32, torch::kFloat64}) {
    const torch::Tensor cost = (3 * torch::randn({2, 1, maxdisp / 4, 3, 5})).to(type);
    const auto [disparity, confidence] =
        disparity_near_mode_with_confidence(cost, maxdisp, height, width, 8.0, 2.5);
    const torch::Tensor want = disparity_near_mode(cost, maxdisp, height, width, 8.0);
    EXPECT_TRUE(torch::equal(disparity, want)) << c10::toString(type);
    EXPECT_TRUE(torch::equal(confidence, disparity_confidence(cost, want, maxdisp, 2.5)))
        << c10::toString(type);
  }
}

TEST(DisparityHead, PredictionWithConfidenceKeepsTheDisparityBitForBit) {
  ModelConfig c;
  c.maxdisp = 32;
  torch::manual_seed(5);
  TriStereoNet net(c);
  const torch::Tensor l = torch::rand({1, 3, 40, 60}), m = torch::rand({1, 3, 40, 60}),
                      r = torch::rand({1, 3, 40, 60});
  const torch::Tensor plain = net->predict(l, m, r);
  const auto with = net->predict_with_confidence(l, m, r, 2.0);
  EXPECT_TRUE(torch::equal(plain, with.disparity));
  EXPECT_EQ(with.confidence.sizes(), plain.sizes());
  EXPECT_THROW(net->predict_with_confidence(l, m, r, 0.0), std::exception);
  // The estimate near the mode: the same with and without the confidence. (This untrained
  // network's distributions are too peaked for it to differ from the mean; the bundled weights'
  // do, tests/python/module_check.py.)
  const torch::Tensor near = net->predict(l, m, r, 4.0);
  const auto near_with = net->predict_with_confidence(l, m, r, 2.0, 4.0);
  EXPECT_TRUE(torch::equal(near, near_with.disparity));
  EXPECT_THROW(net->predict(l, m, r, -1.0), std::exception);
}

}  // namespace
}  // namespace tristereo
