#include "model/disparity_head.h"

#include "model/mac_counter.h"

namespace tristereo {

namespace F = torch::nn::functional;

ClassifierImpl::ClassifierImpl(int64_t c) {
  conv_bn_ = register_module("0", ConvBn3d(ConvOptions{c, c, 3, 1, 1}));
  to_cost_ = register_module("2", make_conv3d(ConvOptions{c, 1, 3, 1, 1}));
}

torch::Tensor ClassifierImpl::forward(const torch::Tensor& volume) {
  const torch::Tensor x = torch::relu(conv_bn_->forward(volume));
  torch::Tensor cost = conv3d(x, to_cost_->weight, {}, ConvOptions{x.size(1), 1, 3, 1, 1});
  MacCounter::record_conv(to_cost_->weight, cost);
  return cost;
}

torch::Tensor regress_disparity(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                int64_t width) {
  MacScope scope("regression");  // upsampling, softmax and soft-argmin
  torch::Tensor up = F::interpolate(cost, F::InterpolateFuncOptions()
                                              .size(std::vector<int64_t>{maxdisp, height, width})
                                              .mode(torch::kTrilinear)
                                              .align_corners(false));
  torch::Tensor prob = torch::softmax(up.squeeze(1), 1);
  torch::Tensor levels = torch::arange(maxdisp, prob.options()).view({1, maxdisp, 1, 1});
  MacCounter::record_other(prob.numel());
  return (prob * levels).sum(1);
}

}  // namespace tristereo
