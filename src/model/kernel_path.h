#pragma once

namespace tristereo {

// Which formulation the layers run. kFast (the default) keeps cost volumes in channels-last-3d
// memory and runs 3D convolutions as 2D ones, fuses correlation and the soft-argmin head and folds
// batch norm at inference; kReference is the plain LibTorch formulation of the Python research
// code, kept as the truth the fast paths are tested against and as the benchmark's baseline.
enum class KernelPath { kFast, kReference };

KernelPath kernel_path();
void set_kernel_path(KernelPath path);
inline bool fast_kernels() { return kernel_path() == KernelPath::kFast; }

// Sets the kernel path for its lifetime (process-wide) and restores the previous one.
class KernelPathScope {
 public:
  explicit KernelPathScope(KernelPath path) : previous_(kernel_path()) { set_kernel_path(path); }
  ~KernelPathScope() { set_kernel_path(previous_); }
  KernelPathScope(const KernelPathScope&) = delete;
  KernelPathScope& operator=(const KernelPathScope&) = delete;

 private:
  KernelPath previous_;
};

}  // namespace tristereo
