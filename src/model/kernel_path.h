#pragma once

#include <string>

namespace torch::nn {
class Module;
}

namespace tristereo {

// Which formulation a dual operation runs.
// - kReference is the plain LibTorch formulation of the Python research code: the oracle the
//   tests hold every fast kernel to (in double precision) and PyTorch parity is measured on.
//   Keep it plain: no layout tricks, no fused or folded steps.
// - kFast (the default) keeps cost volumes in channels-last-3d memory, runs 3D convolutions as 2D
//   ones, fuses the upsampling, softmax and soft-argmin of the head and folds batch norm at
//   inference.
// Each dual operation has one dispatch point that takes the path as an argument and calls its
// `..._reference` or `..._fast` half; modules carry their choice (DualKernel).
enum class KernelPath { kFast, kReference };

// "fast" | "reference"; anything else is an Error naming the accepted values.
KernelPath parse_kernel_path(const std::string& name);
const char* kernel_path_name(KernelPath path);

// A module that runs dual operations. The choice belongs to the module tree, like training mode:
// set_kernel_path sets it on every DualKernel module under a root.
class DualKernel {
 public:
  virtual ~DualKernel() = default;
  KernelPath kernel_path() const { return path_; }

 private:
  friend void set_kernel_path(torch::nn::Module& root, KernelPath path);
  KernelPath path_ = KernelPath::kFast;
};

// Sets `path` on `root` and each of its descendants that is a DualKernel.
void set_kernel_path(torch::nn::Module& root, KernelPath path);

}  // namespace tristereo
