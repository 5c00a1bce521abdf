#pragma once

#include <torch/torch.h>

#include "model/layers.h"

namespace tristereo {

// PSMNet/GwcNet residual block; no ReLU after the addition, as in GwcNet.
class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(int64_t in, int64_t planes, int64_t stride, int64_t dilation);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvBnReLU2d conv1_{nullptr};
  ConvBn2d conv2_{nullptr};
  ConvBn2d downsample_{nullptr};  // 1x1 conv-bn when stride or width changes
};
TORCH_MODULE(BasicBlock);

// GwcNet's feature extractor without the concatenation branch: 320 channels at H/4 x W/4,
// cat(layer2, layer3, layer4). One instance serves all views.
class FeatureExtractionImpl : public torch::nn::Module, public DualKernel {
 public:
  static constexpr int64_t kChannels = 320;

  FeatureExtractionImpl();
  torch::Tensor forward(const torch::Tensor& image);

 private:
  torch::nn::Sequential make_layer(int64_t& in, int64_t planes, int64_t blocks, int64_t stride,
                                   int64_t dilation);

  ReLUChain2d firstconv_{nullptr};
  torch::nn::Sequential layer1_{nullptr}, layer2_{nullptr}, layer3_{nullptr}, layer4_{nullptr};
};
TORCH_MODULE(FeatureExtraction);

}  // namespace tristereo
