#pragma once

#include <torch/torch.h>

namespace tristereo {

// Group-wise correlation volume (GwcNet): for each of `groups` channel groups, the mean over the
// group of ref(x) * target(x - d), for d = 0..levels-1. Cells with x < d are 0.
// ref, target: B x C x H x W with C divisible by groups. Returns B x groups x levels x H x W.
torch::Tensor groupwise_correlation_volume(const torch::Tensor& ref, const torch::Tensor& target,
                                           int64_t levels, int64_t groups);

}  // namespace tristereo
