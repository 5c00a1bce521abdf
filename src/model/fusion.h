#pragma once

#include <torch/torch.h>

#include "core/variant.h"
#include "model/layers.h"

namespace tristereo {

// Fuses the narrow (aligned Left-Middle) and wide (Left-Right) volumes, both B x C x D x H x W.
// add / avg / max: elementwise; top: the C largest of the 2C stacked features per cell;
// cat: concatenation (2C channels out); guided addition: a depth-wise 3D conv + BN per stream
// ("narrow", "wide"), then the sum.
class VolumeFusionImpl : public torch::nn::Module {
 public:
  VolumeFusionImpl(FusionMethod method, int64_t channels);
  torch::Tensor forward(const torch::Tensor& narrow, const torch::Tensor& wide);

  int64_t out_channels() const;

 private:
  FusionMethod method_;
  int64_t channels_;
  ConvBn3d narrow_{nullptr}, wide_{nullptr};
};
TORCH_MODULE(VolumeFusion);

}  // namespace tristereo
