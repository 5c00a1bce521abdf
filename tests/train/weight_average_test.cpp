#include "train/weight_average.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace tristereo {
namespace {

ModelConfig small_model() {
  ModelConfig c;
  c.maxdisp = 16;
  return c;
}

TEST(WeightAverage, FollowsTheMovingAverageOfTheParametersInDouble) {
  torch::manual_seed(4);
  TriStereoNet net(small_model());
  const double decay = 0.9;
  WeightAverage average(*net, decay);
  // The naive average in double over a few changes of the parameters.
  std::vector<torch::Tensor> expected;
  for (const auto& p : net->parameters()) expected.push_back(p.detach().to(torch::kFloat64));
  for (int step = 0; step < 5; ++step) {
    {
      torch::NoGradGuard no_grad;
      for (auto& p : net->parameters()) p.add_(torch::randn_like(p));
    }
    average.update();
    const auto params = net->parameters();
    for (size_t i = 0; i < params.size(); ++i) {
      expected[i] = decay * expected[i] + (1 - decay) * params[i].detach().to(torch::kFloat64);
    }
  }
  std::vector<torch::Tensor> trained;
  for (const auto& p : net->parameters()) trained.push_back(p.detach().clone());
  {
    WeightAverage::Scope scope(&average);
    const auto params = net->parameters();
    for (size_t i = 0; i < params.size(); ++i) {
      const double diff =
          (params[i].detach().to(torch::kFloat64) - expected[i]).abs().max().item<double>();
      EXPECT_LE(diff, 1e-5) << i;
    }
  }
  // The trained parameters come back whole after the scope.
  const auto params = net->parameters();
  for (size_t i = 0; i < params.size(); ++i) EXPECT_TRUE(params[i].equal(trained[i])) << i;
}

TEST(WeightAverage, ResetTakesTheCurrentParametersAndBadDecaysAreRefused) {
  TriStereoNet net(small_model());
  WeightAverage average(*net, 0.5);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : net->parameters()) p.add_(1.0);
  }
  average.reset();
  std::vector<torch::Tensor> now;
  for (const auto& p : net->parameters()) now.push_back(p.detach().clone());
  average.swap();
  const auto params = net->parameters();
  for (size_t i = 0; i < params.size(); ++i) EXPECT_TRUE(params[i].equal(now[i])) << i;
  EXPECT_THROW(WeightAverage(*net, 1.0), Error);
  EXPECT_THROW(WeightAverage(*net, 0.0), Error);
}

}  // namespace
}  // namespace tristereo
