#pragma once

// Guided stereo matching (Poggi et al., CVPR 2019): sparse disparities that are trusted (tri-sgm's
// confident pixels, a LiDAR projected into the Left view) modulate the cost volumes around each
// hint. A cell at level d of a pixel with hint h is multiplied by
//   1 - v + v * k * exp(-(d - h)^2 / (2 c^2)),
// v = 1 where the pixel has a hint and 0 where it has none (weight 1: the volume as it is). The
// peak at the hint lifts its correlation and the tails damp every other level, so the hourglass
// sees one clear match where the hints are and its own evidence elsewhere.

#include <torch/torch.h>

namespace tristereo {

struct GuideOptions {
  double peak = 10.0;  // k: Poggi et al.'s value
  double width = 1.0;  // c, in cost-volume levels (4 px of the full-resolution wide scale)

  void validate() const;  // throws Error naming the bad field
};

// Sparse hints at the cost volume's resolution: B x h x w, `level` the mean hint of each
// factor x factor block of the image in cost-volume levels (disparity / factor), `valid` 1 where
// the block holds a hint, else 0.
struct VolumeHints {
  torch::Tensor level, valid;
  bool defined() const { return level.defined(); }
};

// Hints B x H x W (wide-scale px, 0 or less = none; H, W multiples of `factor`) at 1 / factor.
VolumeHints volume_hints(const torch::Tensor& hints, int64_t factor = 4);

// The B x 1 x D x h x w modulation of a volume with D levels (the formula above).
torch::Tensor guide_weights(const VolumeHints& hints, int64_t levels, const GuideOptions& options);

// `volume` (B x C x D x h x w, any memory format) times its guide weights, in the volume's memory
// format; the volume itself where `hints` is undefined.
torch::Tensor guide_volume(const torch::Tensor& volume, const VolumeHints& hints,
                           const GuideOptions& options);

}  // namespace tristereo
