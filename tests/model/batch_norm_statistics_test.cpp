#include "model/batch_norm_statistics.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <optional>
#include <thread>

#include "core/error.h"
#include "model/kernel_path.h"
#include "model/layers.h"
#include "model/model_test_util.h"
#include "model/tristereo_net.h"

namespace tristereo {
namespace {

// GwcNet's conv-bn 2D and 3D blocks (each with its own fast kernels, which fold the batch norm in
// inference on the running statistics).
struct TwoNormsImpl : torch::nn::Module {
  TwoNormsImpl() {
    block2 = register_module("block2", ConvBn2d(ConvOptions{3, 3, 3, 1, 1}));
    block3 = register_module("block3", ConvBn3d(ConvOptions{2, 4, 3, 1, 1}));
  }
  ConvBn2d block2{nullptr};
  ConvBn3d block3{nullptr};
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

TEST(BatchNormStatistics, InputScopeNormalisesByTheInputAndTouchesNothing) {
  torch::manual_seed(3);
  TwoNorms net;
  torch::NoGradGuard no_grad;
  net->train();  // some history in the running statistics
  for (int i = 0; i < 3; ++i) {
    net->block2->forward(torch::randn({1, 3, 5, 6}));
    net->block3->forward(torch::randn({1, 2, 3, 4, 5}));
  }
  net->eval();
  std::vector<torch::Tensor> kept;
  for (const auto& b : net->named_buffers()) kept.push_back(b.value().clone());

  const torch::Tensor image = torch::randn({1, 3, 5, 6}) * 3 + 2;
  const torch::Tensor volume = torch::randn({1, 2, 3, 4, 5}) * 2 - 1;
  const torch::Tensor running2 = net->block2->forward(image);
  for (KernelPath path : {KernelPath::kFast, KernelPath::kReference}) {
    set_kernel_path(*net, path);
    torch::Tensor y2, y3;
    {
      InputStatisticsScope own;
      EXPECT_TRUE(InputStatisticsScope::active());
      y2 = net->block2->forward(image);
      y3 = net->block3->forward(volume);
    }
    EXPECT_FALSE(InputStatisticsScope::active());
    // The affine terms are 1 and 0 (fresh layers): the output is the normalised convolution.
    const torch::Tensor w2 = net->block2->named_parameters()["0.weight"];
    const torch::Tensor w3 = net->block3->named_parameters()["0.weight"];
    EXPECT_TRUE(torch::allclose(y2.to(torch::kFloat64),
                                normalised_by_own_statistics(torch::conv2d(image, w2, {}, 1, 1)),
                                1e-4, 1e-4))
        << kernel_path_name(path);
    EXPECT_TRUE(torch::allclose(y3.to(torch::kFloat64),
                                normalised_by_own_statistics(torch::conv3d(volume, w3, {}, 1, 1)),
                                1e-4, 1e-4))
        << kernel_path_name(path);
  }
  size_t i = 0;
  for (const auto& b : net->named_buffers()) {
    EXPECT_TRUE(torch::equal(b.value(), kept[i++])) << b.key() << " changed";
  }
  EXPECT_FALSE(net->block2->is_training());
  // Outside the scope the running statistics are used again.
  set_kernel_path(*net, KernelPath::kFast);
  EXPECT_TRUE(torch::allclose(net->block2->forward(image), running2, 1e-5, 1e-5));
}

// The scope is the thread's own: a thread without one predicts on the running statistics while
// another predicts on its input's, with the same network at the same time.
TEST(BatchNormStatistics, ScopeIsPerThread) {
  torch::manual_seed(4);
  TwoNorms net;
  torch::NoGradGuard no_grad;
  net->train();
  for (int i = 0; i < 3; ++i) net->block3->forward(torch::randn({1, 2, 3, 4, 5}));
  net->eval();
  const torch::Tensor volume = torch::randn({1, 2, 3, 4, 5});
  const torch::Tensor running = net->block3->forward(volume);
  torch::Tensor own;
  {
    InputStatisticsScope scope;
    own = net->block3->forward(volume);
  }
  ASSERT_FALSE(torch::allclose(own, running, 1e-2, 1e-2));
  std::vector<torch::Tensor> results(8);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < results.size(); ++t) {
    threads.emplace_back([&, t] {
      torch::NoGradGuard guard;
      std::optional<InputStatisticsScope> scope;
      if (t % 2) scope.emplace();
      for (int k = 0; k < 20; ++k) results[t] = net->block3->forward(volume);
    });
  }
  for (std::thread& t : threads) t.join();
  for (size_t t = 0; t < results.size(); ++t) {
    EXPECT_TRUE(torch::equal(results[t], t % 2 ? own : running)) << "thread " << t;
  }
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
