#include "model/feature_extraction.h"

namespace tristereo {

BasicBlockImpl::BasicBlockImpl(int64_t in, int64_t planes, int64_t stride, int64_t dilation) {
  conv1_ = register_module("conv1", ConvBnReLU2d(ConvOptions{in, planes, 3, stride, 1, dilation}));
  conv2_ = register_module("conv2", ConvBn2d(ConvOptions{planes, planes, 3, 1, 1, dilation}));
  if (stride != 1 || in != planes) {
    downsample_ = register_module("downsample", ConvBn2d(ConvOptions{in, planes, 1, stride, 0}));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor out = conv2_->forward(conv1_->forward(x));
  return out + (downsample_ ? downsample_->forward(x) : x);
}

FeatureExtractionImpl::FeatureExtractionImpl() {
  firstconv_ = register_module(
      "firstconv",
      ReLUChain2d(std::vector<ConvOptions>{{3, 32, 3, 2, 1}, {32, 32, 3, 1, 1}, {32, 32, 3, 1, 1}},
                  /*relu_last=*/true));
  int64_t in = 32;
  layer1_ = register_module("layer1", make_layer(in, 32, 3, 1, 1));
  layer2_ = register_module("layer2", make_layer(in, 64, 16, 2, 1));
  layer3_ = register_module("layer3", make_layer(in, 128, 3, 1, 1));
  layer4_ = register_module("layer4", make_layer(in, 128, 3, 1, 2));
}

torch::nn::Sequential FeatureExtractionImpl::make_layer(int64_t& in, int64_t planes, int64_t blocks,
                                                        int64_t stride, int64_t dilation) {
  torch::nn::Sequential layer;
  layer->push_back(BasicBlock(in, planes, stride, dilation));
  in = planes;
  for (int64_t i = 1; i < blocks; ++i) layer->push_back(BasicBlock(in, planes, 1, dilation));
  return layer;
}

torch::Tensor FeatureExtractionImpl::forward(const torch::Tensor& image) {
  // Channels-last on the fast path: oneDNN's direct NHWC kernels, no reorder around each layer.
  torch::Tensor x = layer1_->forward(firstconv_->forward(
      kernel_path() == KernelPath::kFast ? image.contiguous(at::MemoryFormat::ChannelsLast)
                                         : image));
  torch::Tensor l2 = layer2_->forward(x);
  torch::Tensor l3 = layer3_->forward(l2);
  torch::Tensor l4 = layer4_->forward(l3);
  return torch::cat({l2, l3, l4}, 1);
}

}  // namespace tristereo
