#pragma once

// Flicker: how much a method's error changes from one frame of a sequence to the next at the same
// pixel, |(d_t − g_t) − (d_{t−1} − g_{t−1})|, over the pixels scored in both frames (valid ground
// truth with 0 < g < maxdisp, as measure_disparity scores). For a rig standing still
// (g_t = g_{t−1}) it is the estimate's own frame-to-frame change; for a moving one the truth's
// change is taken out, so that what remains is the method's noise, not the scene's motion.

#include <cstdint>

#include <torch/torch.h>

namespace tristereo {

struct FlickerSums {
  int64_t pixels = 0;
  double abs_change = 0;  // sum of |Δe|
  int64_t over_1px = 0;   // |Δe| > 1 px

  void add(const FlickerSums& o);
};

struct Flicker {
  int64_t pixels = 0;
  double mean = 0;      // px
  double over_1px = 0;  // % of the pixels
};

Flicker finalize(const FlickerSums& s);

// A frame's signed error d − g where scored, NaN elsewhere (H x W, float64): what two frames'
// flicker compares.
torch::Tensor scored_error(const torch::Tensor& pred, const torch::Tensor& gt,
                           const torch::Tensor& valid, double maxdisp);

// Between two consecutive frames' scored_error maps of one size.
FlickerSums measure_flicker(const torch::Tensor& previous_error, const torch::Tensor& error);

}  // namespace tristereo
