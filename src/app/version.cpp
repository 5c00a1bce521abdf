#include "app/version.h"

#include <fmt/format.h>
#include <torch/version.h>

#include <ATen/Context.h>
#include <opencv2/core/version.hpp>

#include "classical/tri_sgm.h"
#include "git_commit.h"  // generated at every build (cmake/git_commit.cmake)
#include "model/precision.h"

namespace tristereo::app {

std::string version_text() {
  const bool bf16 = native_precision() == Precision::kBf16;
  return fmt::format(
      "tristereo {} (git {})\n"
      "LibTorch {} (oneDNN {}), OpenCV {}\n"
      "CPU: tri-sgm's census distances {}; native bf16 {}, so --precision auto runs {}",
      TRISTEREO_VERSION, TRISTEREO_GIT_COMMIT, TORCH_VERSION, at::hasMKLDNN() ? "on" : "off",
      CV_VERSION, tri_sgm_census_kernel(), bf16 ? "yes" : "no (AVX512-BF16/AMX absent)",
      bf16 ? "bf16" : "fp32");
}

}  // namespace tristereo::app
