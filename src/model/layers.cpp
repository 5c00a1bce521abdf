#include "model/layers.h"

#include <cmath>

#include "core/interruption.h"
#include "model/batch_norm_statistics.h"
#include "model/mac_counter.h"
#include "model/planar_conv.h"
#include "model/volume_planes.h"

namespace tristereo {

namespace nn = torch::nn;

nn::Conv2d make_conv2d(const ConvOptions& o) {
  return nn::Conv2d(nn::Conv2dOptions(o.in, o.out, o.kernel)
                        .stride(o.stride)
                        .padding(conv2d_padding(o))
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

namespace {
bool in_place_allowed(const torch::Tensor& t) {
  return !(torch::GradMode::is_enabled() && t.requires_grad());
}
}  // namespace

torch::Tensor relu_of_fresh(torch::Tensor x) {
  return in_place_allowed(x) ? x.relu_() : torch::relu(x);
}

torch::Tensor sum_of_fresh(torch::Tensor fresh, const torch::Tensor& other) {
  if (in_place_allowed(fresh) && in_place_allowed(other) && fresh.sizes() == other.sizes() &&
      fresh.scalar_type() == other.scalar_type()) {
    return fresh.add_(other);
  }
  return fresh + other;
}

torch::Tensor conv3d(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                     const ConvOptions& o, KernelPath path) {
  return path == KernelPath::kReference ? conv3d_reference(x, weight, bias, o)
                                        : conv3d_fast(x, weight, bias, o);
}

torch::Tensor conv3d_reference(const torch::Tensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const ConvOptions& o) {
  return torch::conv3d(x, weight, bias, o.stride, o.padding, o.dilation, o.groups);
}

torch::Tensor conv3d_fast(const torch::Tensor& x, const torch::Tensor& weight,
                          const torch::Tensor& bias, const ConvOptions& o) {
  if (o.dilation == 1) {
    if (o.kernel == 1 && o.stride == 1 && o.padding == 0 && o.groups == 1) {
      return planar_pointwise_conv3d(x, weight, bias);
    }
    if (o.kernel == 3 && o.padding == 1) {
      if (o.groups == 1 && (o.stride == 1 || o.stride == 2)) {
        return planar_conv3d(x, weight, bias, o.stride);
      }
      if (o.groups == o.in && o.in == o.out && o.stride == 1) {
        return planar_depthwise_conv3d(x, weight, bias);
      }
    }
  }
  return conv3d_reference(x, weight, bias, o);
}

namespace {

// Whether a batch norm normalises by its input's own statistics: in training, and in inference
// under an InputStatisticsScope (then it cannot be folded into the convolution).
template <typename BatchNorm>
bool by_own_statistics(const BatchNorm& bn) {
  return bn->is_training() || InputStatisticsScope::active();
}

// A block's batch norm: the module's own in training (it updates the running statistics) and in
// inference on them; under an InputStatisticsScope the input's statistics, the module untouched.
template <typename BatchNorm>
torch::Tensor run_batch_norm(BatchNorm& bn, const torch::Tensor& x) {
  if (bn->is_training() || !InputStatisticsScope::active()) return bn->forward(x);
  return torch::batch_norm(x, bn->weight, bn->bias, {}, {}, /*training=*/true, 0.0,
                           bn->options.eps(), at::globalContext().userEnabledCuDNN());
}

// Batch norm by its own statistics of a channels-last-3d volume, run on its channels-last
// planes (same statistics: over N, D, H, W), where LibTorch has vectorised channels-last
// kernels. In training it follows torch::nn::BatchNorm's update of num_batches_tracked and the
// running statistics; under an InputStatisticsScope it leaves them alone.
torch::Tensor planar_batch_norm(nn::BatchNorm3d& bn, const torch::Tensor& volume) {
  const auto& o = bn->options;
  const bool training = bn->is_training();
  double momentum = o.momentum() ? *o.momentum() : 0.0;
  if (training && o.track_running_stats() && bn->num_batches_tracked.defined()) {
    bn->num_batches_tracked += 1;
    if (!o.momentum()) momentum = 1.0 / bn->num_batches_tracked.item<double>();
  }
  torch::Tensor y = torch::batch_norm(
      volume_as_planes(volume), bn->weight, bn->bias, training ? bn->running_mean : torch::Tensor(),
      training ? bn->running_var : torch::Tensor(),
      /*training=*/true, training ? momentum : 0.0, o.eps(), /*cudnn_enabled=*/false);
  return planes_as_volume(y, volume.size(0));
}

}  // namespace

namespace {

// The dispatch point of a conv-bn block's halves, and the record of its work (the batch norm
// counted as the architecture's, also when the fast half folds it).
template <typename ConvBnImpl>
torch::Tensor conv_bn_forward(ConvBnImpl& block, const torch::Tensor& weight,
                              const torch::Tensor& x) {
  check_interruption();  // before each layer: a caller's Ctrl-C waits for one layer at most
  torch::Tensor y = block.kernel_path() == KernelPath::kReference ? block.forward_reference(x)
                                                                  : block.forward_fast(x);
  MacCounter::record_conv(weight, y);
  MacCounter::record_batch_norm(y);
  return y;
}

}  // namespace

ConvBn2dImpl::ConvBn2dImpl(const ConvOptions& o) : options_(o) {
  conv_ = register_module("0", make_conv2d(o));
  bn_ = register_module("1", nn::BatchNorm2d(o.out));
}

torch::Tensor ConvBn2dImpl::forward(const torch::Tensor& x) {
  return conv_bn_forward(*this, conv_->weight, x);
}

torch::Tensor ConvBn2dImpl::forward_reference(const torch::Tensor& x) {
  return run_batch_norm(bn_, conv_->forward(x));
}

torch::Tensor ConvBn2dImpl::forward_fast(const torch::Tensor& x) {
  if (by_own_statistics(bn_)) return forward_reference(x);
  // Inference: batch norm folded into the convolution's weight and bias (one pass, not two).
  const FoldedBatchNorm f = fold_batch_norm(bn_);
  const ConvOptions& o = options_;
  return torch::conv2d(x, conv_->weight * f.scale.view({-1, 1, 1, 1}), f.shift, o.stride,
                       conv2d_padding(o), o.dilation, o.groups);
}

ConvBn3dImpl::ConvBn3dImpl(const ConvOptions& o) : options_(o) {
  conv_ = register_module("0", make_conv3d(o));
  bn_ = register_module("1", nn::BatchNorm3d(o.out));
}

torch::Tensor ConvBn3dImpl::forward(const torch::Tensor& x) {
  return conv_bn_forward(*this, conv_->weight, x);
}

torch::Tensor ConvBn3dImpl::forward_reference(const torch::Tensor& x) {
  return run_batch_norm(bn_, conv_->forward(x));
}

torch::Tensor ConvBn3dImpl::forward_fast(const torch::Tensor& x) {
  if (by_own_statistics(bn_))
    return planar_batch_norm(bn_, conv3d_fast(x, conv_->weight, {}, options_));
  const FoldedBatchNorm f = fold_batch_norm(bn_);
  return conv3d_fast(x, conv_->weight * f.scale.view({-1, 1, 1, 1, 1}), f.shift, options_);
}

ConvBnReLU2dImpl::ConvBnReLU2dImpl(const ConvOptions& o) {
  inner_ = register_module("0", ConvBn2d(o));
}

torch::Tensor ConvBnReLU2dImpl::forward(const torch::Tensor& x) {
  return relu_of_fresh(inner_->forward(x));
}

ConvBnReLU3dImpl::ConvBnReLU3dImpl(const ConvOptions& o) {
  inner_ = register_module("0", ConvBn3d(o));
}

torch::Tensor ConvBnReLU3dImpl::forward(const torch::Tensor& x) {
  return relu_of_fresh(inner_->forward(x));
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
  torch::Tensor y =
      kernel_path() == KernelPath::kReference ? forward_reference(x) : forward_fast(x);
  MacCounter::record_transposed_conv(deconv_->weight, x, y);
  MacCounter::record_batch_norm(y);
  return y;
}

torch::Tensor DeconvBn3dImpl::forward_reference(const torch::Tensor& x) {
  return run_batch_norm(bn_, deconv_->forward(x));
}

torch::Tensor DeconvBn3dImpl::forward_fast(const torch::Tensor& x) {
  if (by_own_statistics(bn_)) {
    return planar_batch_norm(bn_, planar_conv_transpose3d(x, deconv_->weight, {}));
  }
  const FoldedBatchNorm f = fold_batch_norm(bn_);
  return planar_conv_transpose3d(x, deconv_->weight * f.scale.view({1, -1, 1, 1, 1}), f.shift);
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
