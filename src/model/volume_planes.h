#pragma once

// A cost volume N x C x D x H x W stored channels-last-3d (memory N, D, H, W, C) is, without a
// copy, N*D channels-last images of C channels: "planes". The fast path keeps volumes in that
// memory so that 3D convolutions run as oneDNN's (much faster) 2D convolutions over planes.

#include <torch/torch.h>

#include <vector>

namespace tristereo {

// N x C x D x H x W (any memory) -> (N*D) x C x H x W channels-last view (copies only when the
// volume is not channels-last-3d).
torch::Tensor volume_as_planes(const torch::Tensor& volume);

// (N*D) x C x H x W planes -> N x C x D x H x W volume in channels-last-3d memory.
torch::Tensor planes_as_volume(const torch::Tensor& planes, int64_t batch);

// How gather_depth_taps orders the stacked channels: kTapMajor puts tap t's C channels at
// [t*C, (t+1)*C) (a dense convolution's input), kChannelMajor puts channel c's taps at
// [c*T, (c+1)*T) (a depthwise convolution's groups).
enum class TapOrder { kTapMajor, kChannelMajor };

// Stacks depth neighbours on channels: plane (n, j) of the result holds, for each tap t, the
// depth slice stride*(first + j) + offsets[t] of `volume` (zeros outside [0, D)), for j in
// [0, count). Returns (N*count) x (T*C) x H x W channels-last planes; differentiable.
torch::Tensor gather_depth_taps(const torch::Tensor& volume, const std::vector<int64_t>& offsets,
                                int64_t stride, int64_t count, TapOrder order, int64_t first = 0);

}  // namespace tristereo
