#include "model/batch_norm_statistics.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/error.h"
#include "model/layers.h"
#include "model/model_test_util.h"
#include "model/tristereo_net.h"

namespace tristereo {
namespace {

// A 2D batch norm and a GwcNet conv-bn 3D block (with its own fast kernels).
struct TwoNormsImpl : torch::nn::Module {
  TwoNormsImpl() {
    bn2 = register_module("bn2", torch::nn::BatchNorm2d(3));
    block = register_module("block", ConvBn3d(ConvOptions{2, 4, 3, 1, 1}));
  }
  torch::nn::BatchNorm2d bn2{nullptr};
  ConvBn3d block{nullptr};
};
TORCH_MODULE(TwoNorms);

// (x - mean) / sqrt(var + eps) per channel, the biased variance over all but the channels.
torch::Tensor normalised_by_own_statistics(const torch::Tensor& x) {
  const torch::Tensor d = x.to(torch::kFloat64);
  std::vector<int64_t> dims{0};
  for (int64_t i = 2; i < d.dim(); ++i) dims.push_back(i);
  const torch::Tensor mean = d.mean(dims, /*keepdim=*/true);
  const torch::Tensor var = (d - mean).pow(2).mean(dims, /*keepdim=*/true);
  return (d - mean) / torch::sqrt(var + 1e-5);
}

TEST(BatchNormStatistics, Names) {
  EXPECT_EQ(parse_batch_norm_statistics("input"), BatchNormStatistics::kInput);
  EXPECT_EQ(parse_batch_norm_statistics("running"), BatchNormStatistics::kRunning);
  EXPECT_STREQ(batch_norm_statistics_name(BatchNormStatistics::kInput), "input");
  EXPECT_THROW(parse_batch_norm_statistics("batch"), Error);
}

TEST(BatchNormStatistics, InputScopeNormalisesByTheInputAndKeepsTheRunningOnes) {
  torch::manual_seed(3);
  TwoNorms net;
  torch::NoGradGuard no_grad;
  net->train();  // some history in the running statistics
  for (int i = 0; i < 3; ++i) {
    net->bn2->forward(torch::randn({1, 3, 5, 6}));
    net->block->forward(torch::randn({1, 2, 3, 4, 5}));
  }
  net->eval();
  const auto before = net->named_buffers();
  std::vector<torch::Tensor> kept;
  for (const auto& b : before) kept.push_back(b.value().clone());

  const torch::Tensor image = torch::randn({1, 3, 5, 6}) * 3 + 2;
  const torch::Tensor volume = torch::randn({1, 2, 3, 4, 5}) * 2 - 1;
  torch::Tensor y2, y3;
  {
    InputStatisticsScope own(*net);
    y2 = net->bn2->forward(image);
    y3 = net->block->forward(volume);
  }
  // The affine terms are 1 and 0 (fresh layers): the output is the normalised input.
  EXPECT_TRUE(
      torch::allclose(y2.to(torch::kFloat64), normalised_by_own_statistics(image), 1e-4, 1e-4));
  const auto& w = net->block->named_parameters()["0.weight"];
  EXPECT_TRUE(torch::allclose(y3.to(torch::kFloat64),
                              normalised_by_own_statistics(torch::conv3d(volume, w, {}, 1, 1)),
                              1e-4, 1e-4));
  size_t i = 0;
  for (const auto& b : net->named_buffers()) {
    EXPECT_TRUE(torch::equal(b.value(), kept[i++])) << b.key() << " changed";
  }
  EXPECT_FALSE(net->bn2->is_training());
  ASSERT_TRUE(net->bn2->options.momentum().has_value());
  EXPECT_DOUBLE_EQ(*net->bn2->options.momentum(), 0.1);
  // Outside the scope the running statistics are used again.
  EXPECT_FALSE(torch::allclose(net->bn2->forward(image), y2, 1e-2, 1e-2));
}

// Training normalises every call of a layer by that call's own statistics (the shared
// feature extractor per view, the shared pre-hourglass per stream): predict with input
// statistics is the training-mode forward's final output, and differs from running statistics.
TEST(BatchNormStatistics, NetworkPredictsAsInTraining) {
  torch::manual_seed(5);
  ModelConfig c;
  c.maxdisp = 32;
  TriStereoNet net(c);
  const auto a = testing::shifted_triple(64, 96, 8, 1);
  testing::calibrate_batch_norm(*net, a.left, a.middle, a.right);
  torch::Tensor trained;
  {
    torch::NoGradGuard no_grad;
    net->train();
    trained = net->forward(normalize_imagenet(a.left), normalize_imagenet(a.middle),
                           normalize_imagenet(a.right))
                  .back();
    net->eval();
  }
  testing::calibrate_batch_norm(*net, a.left, a.middle, a.right);
  const torch::Tensor running = net->predict(a.left, a.middle, a.right);
  net->set_batch_norm_statistics(BatchNormStatistics::kInput);
  const torch::Tensor input = net->predict(a.left, a.middle, a.right);
  EXPECT_LT((input - trained).abs().max().item<double>(), 1e-3);
  EXPECT_GT((input - running).abs().max().item<double>(), 0.05);
  net->set_batch_norm_statistics(BatchNormStatistics::kRunning);
  EXPECT_TRUE(torch::equal(net->predict(a.left, a.middle, a.right), running));
}

}  // namespace
}  // namespace tristereo
