#pragma once

// What a TriStereoNet is built from: its variant, range and baseline ratio. Apart from the
// network (model/tristereo_net.h) so that the command line's options know it without LibTorch.

#include <cstdint>
#include <string>

#include "core/variant.h"

namespace tristereo {

struct ModelConfig {
  std::string variant = kDefaultVariant;
  int64_t maxdisp = 192;  // on the wide (LR) scale; divisible by 16; the paper's
  double ratio = 2.0;     // r = b_LR / b_LM
  int64_t groups = 40;    // group-wise correlation groups

  // Beyond these a rig is nonsense rather than wide: at r = 16 the narrow pair's disparities are a
  // sixteenth of the wide pair's (under one cost-volume level for most scenes); 1024 px of
  // disparity is a 4K-wide rig's close range.
  static constexpr double kMaxRatio = 16.0;
  static constexpr int64_t kMaxMaxdisp = 1024;

  // Throws Error naming the bad field.
  void validate() const;
  // Throws Error unless 1 <= ratio <= kMaxRatio (the config's, or one call's geometry).
  static void check_ratio(double ratio);
};

}  // namespace tristereo
