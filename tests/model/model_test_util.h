#pragma once

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "io/state_dict.h"
#include "model/tristereo_net.h"

namespace tristereo::testing {

// Whether `ours` (a float or bf16 kernel's output) lies within its type's rounding of `exact`
// (double): 2^-8 of the value for bf16's 8-bit mantissa, 1e-6 for float, plus `floor`; the
// message names the largest error.
inline ::testing::AssertionResult within_rounding(const torch::Tensor& ours,
                                                  const torch::Tensor& exact, double floor) {
  const double rel = ours.scalar_type() == torch::kBFloat16 ? 1.0 / 256 : 1e-6;
  const torch::Tensor err = (ours.to(torch::kFloat64) - exact).abs();
  if ((err <= exact.abs() * rel + floor).all().item<bool>()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << c10::toString(ours.scalar_type()) << ": max error " << err.max().item<double>();
}

// Gives every batch norm non-trivial statistics and affine terms, and sharpens the final
// classifier (by `sharpen`) so that disparities vary strongly across pixels: makes comparisons
// meaningful. A very sharp head turns the soft-argmin into an argmax, where a rounding-level
// difference can flip a near-tie by whole pixels: comparisons of two float formulations use less.
inline void randomize_for_comparison(TriStereoNetImpl& net, uint64_t seed, double sharpen = 20.0) {
  torch::manual_seed(seed);
  torch::NoGradGuard no_grad;
  for (auto& [key, t] : module_state_dict(net)) {
    auto ends_with = [&](const std::string& s) {
      return key.size() >= s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0;
    };
    if (ends_with("running_mean")) t.normal_(0.0, 0.1);
    if (ends_with("running_var")) t.uniform_(0.5, 1.5);
    if (ends_with("1.weight") && t.dim() == 1) t.uniform_(0.5, 1.5);
    if (ends_with("1.bias")) t.normal_(0.0, 0.1);
    if (key.rfind("classif", 0) == 0 && ends_with("2.weight")) t.mul_(sharpen);
  }
}

// Sets every batch norm's running statistics to the batch statistics of one forward pass on
// these images, so that activations keep unit scale through the whole network as in a trained
// one (random weights with random statistics grow activations to ~1e6, where the soft-argmin is
// an argmax and float formulations cannot be compared to a fraction of a pixel).
inline void calibrate_batch_norm(TriStereoNetImpl& net, const torch::Tensor& left,
                                 const torch::Tensor& middle, const torch::Tensor& right) {
  for (const auto& m : net.modules(/*include_self=*/false)) {
    if (auto* b2 = m->as<torch::nn::BatchNorm2d>()) b2->options.momentum(1.0);
    if (auto* b3 = m->as<torch::nn::BatchNorm3d>()) b3->options.momentum(1.0);
  }
  torch::NoGradGuard no_grad;
  net.train();
  net.forward(normalize_imagenet(left), normalize_imagenet(middle), normalize_imagenet(right));
  net.eval();
}

// A textured left view and views shifted by `shift_lr` (right) and shift_lr / 2 (middle).
struct SyntheticTriple {
  torch::Tensor left, middle, right;
};

inline SyntheticTriple shifted_triple(int64_t h, int64_t w, int64_t shift_lr, uint64_t seed) {
  torch::manual_seed(seed);
  torch::Tensor wide = torch::rand({1, 3, h, w + shift_lr});
  namespace F = torch::nn::functional;
  wide = F::avg_pool2d(wide, F::AvgPool2dFuncOptions(3).stride(1).padding(1));
  // Pixel (x) of left matches (x - d) of the other views.
  return {wide.narrow(3, shift_lr, w), wide.narrow(3, shift_lr - shift_lr / 2, w),
          wide.narrow(3, 0, w)};
}

}  // namespace tristereo::testing
