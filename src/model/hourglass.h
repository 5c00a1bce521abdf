#pragma once

#include <torch/torch.h>

#include "model/layers.h"

namespace tristereo {

// GwcNet's `hourglass(c)`: two stride-2 3D conv stages down, two transposed convs up, with
// 1x1x1 `redir` skips. Keeps the input shape (D, H, W divisible by 4).
class HourglassImpl : public torch::nn::Module {
 public:
  explicit HourglassImpl(int64_t channels);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvBnReLU3d conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr}, conv4_{nullptr};
  DeconvBn3d conv5_{nullptr}, conv6_{nullptr};
  ConvBn3d redir1_{nullptr}, redir2_{nullptr};
};
TORCH_MODULE(Hourglass);

}  // namespace tristereo
