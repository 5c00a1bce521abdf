#pragma once

// Training-time augmentation of a sample: what real rigs do to images that rendered or curated
// data does not (scale, per-camera exposure and colour, noise, blur, imperfect rectification,
// things seen by one camera only).

#include <random>

#include "data/sample.h"

namespace tristereo {

struct AugmentOptions {
  // Random resize of all views and the ground truth (disparity scaled with the image), drawn
  // log-uniformly in [scale_min, scale_max]; never below what the crop needs.
  double scale_min = 1.0, scale_max = 1.0;
  // Photometric changes, each uniform in [1 - x, 1 + x]: gain, gamma, per-channel colour.
  double gain = 0, gamma = 0, color = 0;
  double noise = 0;  // largest Gaussian noise sigma (on [0, 1] pixels)
  double blur = 0;   // probability of a Gaussian blur (sigma 0.5..1.5 px) per view
  // Per view (true, a rig's cameras differ) or one change for all views (false: keeps the
  // photometric loss of self-supervised stages meaningful).
  bool asymmetric = true;
  double vertical_shift = 0;  // largest |dy| (px) of M and R: imperfect rectification
  double occlusion = 0;       // probability of an occluding patch in M or R (not in L)

  bool photometric() const { return gain > 0 || gamma > 0 || color > 0 || noise > 0 || blur > 0; }
  // Throws Error naming the bad field.
  void validate() const;
};

// The training view of `sample`: rescaled, a random height x width window, then the photometric
// and geometric changes. With default options it is exactly the random crop
// `sample.crop(random_window(...))` with the same draws from `rng`.
Sample training_view(const Sample& sample, const AugmentOptions& options, int height, int width,
                     std::mt19937_64& rng);

// The factors commands and recipes may ask `rescale` for (eval --resize, validation.resize).
inline constexpr double kMinRescale = 0.05, kMaxRescale = 8.0;

// All views and the ground truth resized by `factor` (disparity values times factor; the sparse
// ground truth by nearest neighbour, so no invalid pixel leaks into a valid one).
Sample rescale(const Sample& sample, double factor);

}  // namespace tristereo
