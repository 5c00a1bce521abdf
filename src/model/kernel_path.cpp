#include "model/kernel_path.h"

#include <torch/nn/module.h>

#include "core/error.h"

namespace tristereo {

KernelPath parse_kernel_path(const std::string& name) {
  if (name == "fast") return KernelPath::kFast;
  if (name == "reference") return KernelPath::kReference;
  throw Error("unknown kernel path '" + name + "' (expected fast or reference)");
}

const char* kernel_path_name(KernelPath path) {
  return path == KernelPath::kFast ? "fast" : "reference";
}

void set_kernel_path(torch::nn::Module& root, KernelPath path) {
  if (auto* d = dynamic_cast<DualKernel*>(&root)) d->path_ = path;
  for (const auto& m : root.modules(/*include_self=*/false)) {
    if (auto* d = dynamic_cast<DualKernel*>(m.get())) d->path_ = path;
  }
}

}  // namespace tristereo
