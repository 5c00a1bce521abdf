#pragma once

// `tristereo --version`: what a bug report needs to name the build.

#include <string>

namespace tristereo::app {

// The version, the git commit built, the LibTorch and OpenCV versions, and the CPU features the
// kernels use on this machine (tri-sgm's census distances, native bf16 for --precision auto).
std::string version_text();

}  // namespace tristereo::app
