#include "model/layers.h"

#include <cmath>

#include "model/mac_counter.h"

namespace tristereo {

namespace nn = torch::nn;

torch::Tensor counted_forward(nn::Conv2d& conv, const torch::Tensor& x) {
  torch::Tensor y = conv->forward(x);
  MacCounter::record_conv(conv->weight, y);
  return y;
}

torch::Tensor counted_forward(nn::Conv3d& conv, const torch::Tensor& x) {
  torch::Tensor y = conv->forward(x);
  MacCounter::record_conv(conv->weight, y);
  return y;
}

torch::Tensor counted_forward(nn::ConvTranspose3d& conv, const torch::Tensor& x) {
  torch::Tensor y = conv->forward(x);
  MacCounter::record_transposed_conv(conv->weight, x, y);
  return y;
}

torch::Tensor counted_forward(nn::BatchNorm2d& bn, const torch::Tensor& x) {
  torch::Tensor y = bn->forward(x);
  MacCounter::record_batch_norm(y);
  return y;
}

torch::Tensor counted_forward(nn::BatchNorm3d& bn, const torch::Tensor& x) {
  torch::Tensor y = bn->forward(x);
  MacCounter::record_batch_norm(y);
  return y;
}

nn::Conv2d make_conv2d(const ConvOptions& o) {
  return nn::Conv2d(nn::Conv2dOptions(o.in, o.out, o.kernel)
                        .stride(o.stride)
                        .padding(o.dilation > 1 ? o.dilation : o.padding)
                        .dilation(o.dilation)
                        .groups(o.groups)
                        .bias(false));
}

nn::Conv3d make_conv3d(const ConvOptions& o) {
  return nn::Conv3d(nn::Conv3dOptions(o.in, o.out, o.kernel)
                        .stride(o.stride)
                        .padding(o.padding)
                        .groups(o.groups)
                        .bias(false));
}

ConvBn2dImpl::ConvBn2dImpl(const ConvOptions& o) {
  conv_ = register_module("0", make_conv2d(o));
  bn_ = register_module("1", nn::BatchNorm2d(o.out));
}

torch::Tensor ConvBn2dImpl::forward(const torch::Tensor& x) {
  return counted_forward(bn_, counted_forward(conv_, x));
}

ConvBn3dImpl::ConvBn3dImpl(const ConvOptions& o) {
  conv_ = register_module("0", make_conv3d(o));
  bn_ = register_module("1", nn::BatchNorm3d(o.out));
}

torch::Tensor ConvBn3dImpl::forward(const torch::Tensor& x) {
  return counted_forward(bn_, counted_forward(conv_, x));
}

ConvBnReLU2dImpl::ConvBnReLU2dImpl(const ConvOptions& o) {
  inner_ = register_module("0", ConvBn2d(o));
}

torch::Tensor ConvBnReLU2dImpl::forward(const torch::Tensor& x) {
  return torch::relu(inner_->forward(x));
}

ConvBnReLU3dImpl::ConvBnReLU3dImpl(const ConvOptions& o) {
  inner_ = register_module("0", ConvBn3d(o));
}

torch::Tensor ConvBnReLU3dImpl::forward(const torch::Tensor& x) {
  return torch::relu(inner_->forward(x));
}

DeconvBn3dImpl::DeconvBn3dImpl(int64_t in, int64_t out) {
  deconv_ = register_module("0", nn::ConvTranspose3d(nn::ConvTranspose3dOptions(in, out, 3)
                                                         .stride(2)
                                                         .padding(1)
                                                         .output_padding(1)
                                                         .bias(false)));
  bn_ = register_module("1", nn::BatchNorm3d(out));
}

torch::Tensor DeconvBn3dImpl::forward(const torch::Tensor& x) {
  return counted_forward(bn_, counted_forward(deconv_, x));
}

void init_gwcnet_weights(nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (const auto& m : module.modules(/*include_self=*/false)) {
    // GwcNet's rule n = prod(kernel) * out_channels; transposed convolutions keep the default.
    auto init_conv = [](torch::Tensor& w, int64_t out_channels, int64_t kernel_numel) {
      const double n = static_cast<double>(kernel_numel * out_channels);
      w.normal_(0.0, std::sqrt(2.0 / n));
    };
    if (auto* c2 = m->as<nn::Conv2d>()) {
      init_conv(c2->weight, c2->options.out_channels(), c2->weight[0][0].numel());
    } else if (auto* c3 = m->as<nn::Conv3d>()) {
      init_conv(c3->weight, c3->options.out_channels(), c3->weight[0][0].numel());
    } else if (auto* b2 = m->as<nn::BatchNorm2d>()) {
      b2->weight.fill_(1.0);
      b2->bias.zero_();
    } else if (auto* b3 = m->as<nn::BatchNorm3d>()) {
      b3->weight.fill_(1.0);
      b3->bias.zero_();
    }
  }
}

}  // namespace tristereo
