#include "model/kernel_path.h"

#include <atomic>

namespace tristereo {

namespace {
// Process-wide: a Predictor may run the network on another thread than the one that chose.
std::atomic<KernelPath> g_path{KernelPath::kFast};
}  // namespace

KernelPath kernel_path() { return g_path.load(std::memory_order_relaxed); }
void set_kernel_path(KernelPath path) { g_path.store(path, std::memory_order_relaxed); }

}  // namespace tristereo
