#pragma once

// The convolution + batch-norm building blocks of GwcNet, with GwcNet's submodule names so that
// state-dict keys match PyTorch ("<name>.0.weight" for the convolution, "<name>.1.*" for the
// batch norm), and with their work recorded by an active MacCounter.

#include <torch/torch.h>

#include "model/kernel_path.h"

namespace tristereo {

struct ConvOptions {
  int64_t in = 0;
  int64_t out = 0;
  int64_t kernel = 3;
  int64_t stride = 1;
  int64_t padding = 1;
  int64_t dilation = 1;
  int64_t groups = 1;
};

// GwcNet pads a dilated convolution by its dilation, others by `padding`.
inline int64_t conv2d_padding(const ConvOptions& o) {
  return o.dilation > 1 ? o.dilation : o.padding;
}
torch::nn::Conv2d make_conv2d(const ConvOptions& o);
torch::nn::Conv3d make_conv3d(const ConvOptions& o);

// ReLU and sum of tensors a layer has just made: in place where autograd does not need them
// (inference, on either kernel path: same values), which saves a volume-sized allocation each.
torch::Tensor relu_of_fresh(torch::Tensor x);
torch::Tensor sum_of_fresh(torch::Tensor fresh, const torch::Tensor& other);

// A 3D convolution of options `o` with `weight` and optional `bias`, the dispatch point of its
// halves: the reference is torch's conv3d; the fast half runs GwcNet's 3D shapes as planar (2D)
// convolutions on channels-last-3d volumes (other shapes: torch's conv3d).
torch::Tensor conv3d(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                     const ConvOptions& o, KernelPath path);
torch::Tensor conv3d_reference(const torch::Tensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const ConvOptions& o);
torch::Tensor conv3d_fast(const torch::Tensor& x, const torch::Tensor& weight,
                          const torch::Tensor& bias, const ConvOptions& o);

// Batch norm at inference as a per-channel affine map y = scale * x + shift, to fold into the
// preceding convolution.
struct FoldedBatchNorm {
  torch::Tensor scale, shift;
};
template <typename BatchNorm>
FoldedBatchNorm fold_batch_norm(const BatchNorm& bn) {
  const torch::Tensor scale = bn->weight / torch::sqrt(bn->running_var + bn->options.eps());
  return {scale, bn->bias - bn->running_mean * scale};
}

// GwcNet `convbn`: Conv2d (padding = dilation when dilated) + BatchNorm2d. The fast half folds
// the batch norm into the convolution when it uses running statistics. forward dispatches and
// records the work (the folded batch norm counted as the architecture's).
class ConvBn2dImpl : public torch::nn::Module, public DualKernel {
 public:
  explicit ConvBn2dImpl(const ConvOptions& o);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor forward_reference(const torch::Tensor& x);
  torch::Tensor forward_fast(const torch::Tensor& x);

 private:
  ConvOptions options_;
  torch::nn::Conv2d conv_{nullptr};
  torch::nn::BatchNorm2d bn_{nullptr};
};
TORCH_MODULE(ConvBn2d);

// GwcNet `convbn_3d`: Conv3d + BatchNorm3d; the fast half runs planar convolutions (conv3d_fast)
// and batch norm on channels-last planes, folded at inference.
class ConvBn3dImpl : public torch::nn::Module, public DualKernel {
 public:
  explicit ConvBn3dImpl(const ConvOptions& o);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor forward_reference(const torch::Tensor& x);
  torch::Tensor forward_fast(const torch::Tensor& x);

 private:
  ConvOptions options_;
  torch::nn::Conv3d conv_{nullptr};
  torch::nn::BatchNorm3d bn_{nullptr};
};
TORCH_MODULE(ConvBn3d);

// `nn.Sequential(convbn(...), nn.ReLU())`: the conv-bn sits at "0".
class ConvBnReLU2dImpl : public torch::nn::Module {
 public:
  explicit ConvBnReLU2dImpl(const ConvOptions& o);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvBn2d inner_{nullptr};
};
TORCH_MODULE(ConvBnReLU2d);

class ConvBnReLU3dImpl : public torch::nn::Module {
 public:
  explicit ConvBnReLU3dImpl(const ConvOptions& o);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvBn3d inner_{nullptr};
};
TORCH_MODULE(ConvBnReLU3d);

// `nn.Sequential(nn.ConvTranspose3d(in, out, 3, padding=1, output_padding=1, stride=2), BN3d)`:
// doubles each spatial size. The fast half is the planar transposed convolution, its batch norm
// as ConvBn3d's.
class DeconvBn3dImpl : public torch::nn::Module, public DualKernel {
 public:
  DeconvBn3dImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor forward_reference(const torch::Tensor& x);
  torch::Tensor forward_fast(const torch::Tensor& x);

 private:
  torch::nn::ConvTranspose3d deconv_{nullptr};
  torch::nn::BatchNorm3d bn_{nullptr};
};
TORCH_MODULE(DeconvBn3d);

// `nn.Sequential(convbn, ReLU, convbn, ReLU, ...)`: conv-bn blocks at the even indices, a ReLU
// after each, except after the last when `relu_last` is false (GwcNet's dres1).
template <typename ConvBn>
class ReLUChainImpl : public torch::nn::Module {
 public:
  ReLUChainImpl(const std::vector<ConvOptions>& layers, bool relu_last) : relu_last_(relu_last) {
    for (size_t i = 0; i < layers.size(); ++i) {
      blocks_.push_back(register_module(std::to_string(2 * i), ConvBn(layers[i])));
    }
  }

  torch::Tensor forward(torch::Tensor x) {
    for (size_t i = 0; i < blocks_.size(); ++i) {
      x = blocks_[i]->forward(x);
      if (relu_last_ || i + 1 < blocks_.size()) x = relu_of_fresh(x);
    }
    return x;
  }

 private:
  std::vector<ConvBn> blocks_;
  bool relu_last_;
};
class ReLUChain2d : public torch::nn::ModuleHolder<ReLUChainImpl<ConvBn2d>> {
 public:
  using torch::nn::ModuleHolder<ReLUChainImpl<ConvBn2d>>::ModuleHolder;
};
class ReLUChain3d : public torch::nn::ModuleHolder<ReLUChainImpl<ConvBn3d>> {
 public:
  using torch::nn::ModuleHolder<ReLUChainImpl<ConvBn3d>>::ModuleHolder;
};

// GwcNet's initialisation: convolutions N(0, sqrt(2 / (k^n * out))), batch norm weight 1, bias 0
// (transposed convolutions keep the LibTorch default, as in GwcNet).
void init_gwcnet_weights(torch::nn::Module& module);

}  // namespace tristereo
