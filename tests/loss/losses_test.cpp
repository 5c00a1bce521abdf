#include "loss/losses.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/torch_file.h"
#include "loss/training_loss.h"
#include "test_util.h"

namespace tristereo {
namespace {

TEST(Losses, HuberByHand) {
  const auto pred = torch::tensor({0.0, 0.1, 1.0, 3.0}).view({1, 1, 4});
  const auto gt = torch::zeros({1, 1, 4}, torch::kFloat64);
  const auto valid = torch::tensor({true, true, true, false}).view({1, 1, 4});
  // 0, 0.5 * 0.01, 0.25 * (1 - 0.125); the fourth is masked out.
  EXPECT_NEAR(huber_loss(pred, gt, valid, 0.25).item<double>(), (0.005 + 0.21875) / 3, 1e-9);
  // delta = 1 is smooth-L1.
  EXPECT_NEAR(huber_loss(pred, gt, valid, 1.0).item<double>(), (0.005 + 0.5) / 3, 1e-9);
  EXPECT_EQ(huber_loss(pred, gt, torch::zeros_like(valid), 0.25).item<double>(), 0.0);
}

TEST(Losses, WarpByIntegerDisparityShiftsExactly) {
  const auto img = torch::arange(2 * 3 * 4 * 10, torch::kFloat64).view({2, 3, 4, 10});
  const auto d = torch::full({2, 4, 10}, 3.0, torch::kFloat64);
  torch::Tensor inside;
  const auto w = warp_by_disparity(img, d, 1.0, &inside);
  using torch::indexing::Slice;
  EXPECT_TRUE(torch::allclose(w.index({Slice(), Slice(), Slice(), Slice(3, 10)}),
                              img.index({Slice(), Slice(), Slice(), Slice(0, 7)})));
  EXPECT_FALSE(inside[0][0][2].item<bool>());
  EXPECT_TRUE(inside[0][0][3].item<bool>());
  // scale 0.5: the middle view at d / 2.
  const auto half = warp_by_disparity(img, torch::full({2, 4, 10}, 4.0, torch::kFloat64), 0.5);
  EXPECT_TRUE(torch::allclose(half.index({Slice(), Slice(), Slice(), Slice(2, 10)}),
                              img.index({Slice(), Slice(), Slice(), Slice(0, 8)})));
}

TEST(Losses, VerticalWarpShiftsAlongColumns) {
  const auto img = torch::arange(2 * 3 * 10 * 4, torch::kFloat64).view({2, 3, 10, 4});
  torch::Tensor inside;
  // scale -0.5, disparity 4: a view above, its match 2 rows further down.
  const auto w =
      warp_by_vertical_disparity(img, torch::full({2, 10, 4}, 4.0, torch::kFloat64), -0.5, &inside);
  using torch::indexing::Slice;
  EXPECT_TRUE(torch::allclose(w.index({Slice(), Slice(), Slice(0, 8)}),
                              img.index({Slice(), Slice(), Slice(2, 10)})));
  EXPECT_TRUE(inside[0][7][0].item<bool>());
  EXPECT_FALSE(inside[0][8][0].item<bool>());
}

TEST(Losses, PhotometricTermOfAnLShapedRigWarpsTopAlongColumns) {
  // Left is Top moved up by d / r: with the true disparity, the L-shaped warp reconstructs Left
  // where the in-line warp (along rows) does not.
  torch::manual_seed(4);
  const auto top = torch::rand({1, 3, 24, 20});
  using torch::indexing::Slice;
  auto left = torch::zeros_like(top);
  left.index_put_({Slice(), Slice(), Slice(0, 21)}, top.index({Slice(), Slice(), Slice(3, 24)}));
  const auto d = torch::full({1, 24, 20}, 6.0);  // r = 2: 3 rows
  LossConfig c;
  c.lambda_d = 0;
  c.lambda_p = 1;
  c.alpha = 0;  // L1 alone: exact where the warp is exact
  c.views = PhotometricViews::kMiddle;
  c.ratio = 2;
  c.output_weights = {1.0};
  const double l_shaped =
      training_loss({d}, left, top, left, {}, {}, c, RigLayout::kLShaped).total.item<double>();
  const double in_line = training_loss({d}, left, top, left, {}, {}, c).total.item<double>();
  EXPECT_LT(l_shaped, 1e-6);
  EXPECT_GT(in_line, 0.1);
}

TEST(Losses, PhotometricAndSmoothnessByConstruction) {
  torch::manual_seed(1);
  const auto img = torch::rand({1, 3, 8, 8}, torch::kFloat64);
  const auto all = torch::ones({1, 8, 8}, torch::kFloat64);
  EXPECT_NEAR(ssim_3x3(img, img).min().item<double>(), 1.0, 1e-9);
  EXPECT_NEAR(photometric_loss(img, img, all).item<double>(), 0.0, 1e-9);
  EXPECT_GT(photometric_loss(img, 1 - img, all).item<double>(), 0.1);
  // A constant disparity is perfectly smooth; a step costs exp(-|dI|) where it steps.
  EXPECT_EQ(smoothness_loss(torch::full({1, 8, 8}, 5.0, torch::kFloat64), img).item<double>(), 0);
  const auto flat = torch::zeros({1, 3, 8, 8}, torch::kFloat64);
  auto step = torch::zeros({1, 8, 8}, torch::kFloat64);
  step.index_put_({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(4)},
                  2.0);
  // dx: one step of 2 per row, 8 rows, over 8 x 7 differences; dy: none.
  EXPECT_NEAR(smoothness_loss(step, flat).item<double>(), 2.0 * 8 / 56, 1e-12);
}

TEST(Losses, MatchPyTorchComputingTheSame) {
  TRISTEREO_REQUIRE_PYTHON_TORCH();
  testing::TempDir dir;
  torch::manual_seed(3);
  const auto left = torch::rand({2, 3, 12, 20}), right = torch::rand({2, 3, 12, 20});
  const auto disp = torch::rand({2, 12, 20}) * 6, gt = torch::rand({2, 12, 20}) * 6;
  const auto valid = torch::rand({2, 12, 20}) > 0.3;
  torch::Tensor inside;
  const auto recon = warp_by_disparity(right, disp, 1.0, &inside);
  c10::impl::GenericDict d(c10::StringType::get(), c10::AnyType::get());
  d.insert(std::string("left"), left);
  d.insert(std::string("right"), right);
  d.insert(std::string("disp"), disp);
  d.insert(std::string("gt"), gt);
  d.insert(std::string("valid"), valid);
  d.insert(std::string("huber"), huber_loss(disp, gt, valid, 0.25));
  d.insert(std::string("photometric"), photometric_loss(left, recon, inside, 0.85));
  d.insert(std::string("smoothness"), smoothness_loss(disp, left));
  write_torch_file(dir.file("losses.pt"), d);
  EXPECT_EQ(testing::run_python(testing::source_path("tests/python/losses_check.py") + " " +
                                dir.file("losses.pt")),
            0);
}

TEST(Losses, TrainingLossWeightsTermsAndOutputs) {
  torch::manual_seed(2);
  const auto img = torch::rand({1, 3, 16, 16});
  const auto gt = torch::rand({1, 16, 16}) * 10 + 1;
  const auto valid = torch::ones({1, 16, 16}, torch::kBool);
  const auto d0 = gt + 0.1, d1 = gt + 2.0;
  LossConfig c;
  c.lambda_d = 1;
  c.output_weights = {0.5, 1.0};
  c.maxdisp = 64;
  const auto t = training_loss({d0, d1}, img, img, img, gt, valid, c);
  const double h0 = 0.5 * 0.01, h1 = 0.25 * (2.0 - 0.125);
  EXPECT_NEAR(t.total.item<double>(), 0.5 * h0 + 1.0 * h1, 1e-5);
  c.lambda_d = 0;
  c.lambda_p = 1;
  c.lambda_s = 0.1;
  EXPECT_GT(training_loss({d0, d1}, img, img, img, {}, {}, c).total.item<double>(), 0);
  c.lambda_d = 1;
  EXPECT_THROW(training_loss({d0, d1}, img, img, img, {}, {}, c), Error);
}

}  // namespace
}  // namespace tristereo
