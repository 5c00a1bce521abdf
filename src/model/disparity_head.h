#pragma once

#include <utility>

#include <torch/torch.h>

#include "model/layers.h"

namespace tristereo {

// GwcNet's `classif`: conv-bn-relu, then Conv3d c -> 1; gives B x 1 x D x H/4 x W/4 costs.
class ClassifierImpl : public torch::nn::Module, public DualKernel {
 public:
  explicit ClassifierImpl(int64_t channels);
  torch::Tensor forward(const torch::Tensor& volume);

 private:
  ConvBn3d conv_bn_{nullptr};
  torch::nn::Conv3d to_cost_{nullptr};
};
TORCH_MODULE(Classifier);

// Trilinear upsampling of B x 1 x D x h x w costs to maxdisp x height x width (align_corners
// false, as GwcNet's F.upsample), softmax over disparity and soft-argmin sum_d d p(d).
// Returns B x height x width disparities. The dispatch point of two halves:
// - the reference builds the maxdisp x height x width volume as GwcNet does;
// - the fast half never builds it, in training neither: bilinear upsampling in (h, w), then per
//   block of pixels the depth upsampling as a product with the linear-interpolation matrix,
//   softmax and expectation (in float32 also under bf16 autocast), with its own backward that
//   recomputes each block.
torch::Tensor regress_disparity(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                int64_t width, KernelPath path);
torch::Tensor regress_disparity_reference(const torch::Tensor& cost, int64_t maxdisp,
                                          int64_t height, int64_t width);
torch::Tensor regress_disparity_fast(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                     int64_t width);

// How sure the network is of `disparity` (B x H x W, from the same costs): the probability mass
// of the upsampled softmax within `radius` px of it, per pixel in [0, 1]. Computed blockwise in
// float32 like the fast head, never building the maxdisp x H x W volume; no autograd.
torch::Tensor disparity_confidence(const torch::Tensor& cost, const torch::Tensor& disparity,
                                   int64_t maxdisp, double radius);

// Inference's alternative to the soft-argmin: the mean of the upsampled distribution within
// `radius` px of its most probable level (the first of equal ones), renormalised. Where the
// distribution has two modes (a depth edge, a half-occluded band), the mean over all levels
// falls between them, this estimate on the stronger one. Blockwise in float32 like the fast
// head; no autograd. B x H x W.
torch::Tensor disparity_near_mode(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                  int64_t width, double radius);

// Both in one pass over the distribution: disparity_near_mode(estimate_radius) and
// disparity_confidence(confidence_radius) of that estimate, each as those give it.
std::pair<torch::Tensor, torch::Tensor> disparity_near_mode_with_confidence(
    const torch::Tensor& cost, int64_t maxdisp, int64_t height, int64_t width,
    double estimate_radius, double confidence_radius);

// The maxdisp x levels matrix of 1D linear upsampling with align_corners false (torch's
// F.interpolate): row k holds the weights of output level k on the input levels.
torch::Tensor linear_upsampling_matrix(int64_t levels, int64_t maxdisp);

}  // namespace tristereo
