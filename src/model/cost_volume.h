#pragma once

#include <torch/torch.h>

#include "model/kernel_path.h"

namespace tristereo {

// Group-wise correlation volume (GwcNet): for each of `groups` channel groups, the mean over the
// group of ref(x) * target(x - d), for d = 0..levels-1. Cells with x < d are 0.
// ref, target: B x C x H x W with C divisible by groups. Returns B x groups x levels x H x W, in
// the layout the kernel path's consumers take (channels-last-3d on the fast path); the values do
// not depend on the path.
torch::Tensor groupwise_correlation_volume(const torch::Tensor& ref, const torch::Tensor& target,
                                           int64_t levels, int64_t groups, KernelPath path);

// The same for a vertical pair whose target camera stands above the reference (an L-shaped rig's
// Top): the mean of ref(y, x) * target(y + d, x), cells with y + d >= H are 0. As the paper says,
// both feature maps are turned by 90 degrees (transposed, then mirrored so that the target's
// match lies at x - d), the horizontal volume is built and turned back.
torch::Tensor vertical_correlation_volume(const torch::Tensor& ref, const torch::Tensor& target,
                                          int64_t levels, int64_t groups, KernelPath path);

}  // namespace tristereo
