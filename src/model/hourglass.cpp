#include "model/hourglass.h"

namespace tristereo {

HourglassImpl::HourglassImpl(int64_t c) {
  conv1_ = register_module("conv1", ConvBnReLU3d(ConvOptions{c, 2 * c, 3, 2, 1}));
  conv2_ = register_module("conv2", ConvBnReLU3d(ConvOptions{2 * c, 2 * c, 3, 1, 1}));
  conv3_ = register_module("conv3", ConvBnReLU3d(ConvOptions{2 * c, 4 * c, 3, 2, 1}));
  conv4_ = register_module("conv4", ConvBnReLU3d(ConvOptions{4 * c, 4 * c, 3, 1, 1}));
  conv5_ = register_module("conv5", DeconvBn3d(4 * c, 2 * c));
  conv6_ = register_module("conv6", DeconvBn3d(2 * c, c));
  redir1_ = register_module("redir1", ConvBn3d(ConvOptions{c, c, 1, 1, 0}));
  redir2_ = register_module("redir2", ConvBn3d(ConvOptions{2 * c, 2 * c, 1, 1, 0}));
}

torch::Tensor HourglassImpl::forward(const torch::Tensor& x) {
  torch::Tensor c1 = conv1_->forward(x);
  torch::Tensor c2 = conv2_->forward(c1);
  torch::Tensor c4 = conv4_->forward(conv3_->forward(c2));
  torch::Tensor c5 = relu_of_fresh(sum_of_fresh(conv5_->forward(c4), redir2_->forward(c2)));
  return relu_of_fresh(sum_of_fresh(conv6_->forward(c5), redir1_->forward(x)));
}

}  // namespace tristereo
