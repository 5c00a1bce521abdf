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
  // Largest shift (px) of M and R across their epipolar lines, imperfect rectification: |dy| of
  // M and R, |dx| of an L-shaped rig's Top.
  double vertical_shift = 0;
  double occlusion = 0;  // probability of an occluding patch in M (or T) or R (not in L)
  // Probability that the window is, of kBlankCandidates random ones, the one with the most
  // blank pixels with ground truth (blank_pixels): blank walls are where the network fails on
  // scenes it has not seen, and uniform crops rarely hold one.
  double blank_crops = 0;

  static constexpr int kBlankCandidates = 8;
  // Blank: the Left view's mean grey gradient over a 9 x 9 box below this ([0, 1] units per
  // pixel; about 1.3 grey levels). On the training sets' view1 it marks 58 % of Midd2, 33 % of
  // Wood2, 1 % of Cloth3.
  static constexpr double kBlankGradient = 0.005;

  bool photometric() const { return gain > 0 || gamma > 0 || color > 0 || noise > 0 || blur > 0; }
  // Throws Error naming the bad field.
  void validate() const;
};

// The training view of `sample`: rescaled, a random height x width window, then the photometric
// and geometric changes. With default options it is exactly the random crop
// `sample.crop(random_window(...))` with the same draws from `rng`.
Sample training_view(const Sample& sample, const AugmentOptions& options, int height, int width,
                     std::mt19937_64& rng);

// 1 where `sample`'s Left view is blank (AugmentOptions::kBlankGradient) and the ground truth
// is valid, else 0 (CV_8U, the sample's size).
cv::Mat blank_pixels(const Sample& sample);

// The window of `count` random height x width ones (random_window's draws) that holds the
// most pixels of `mask` (the first on ties).
cv::Rect window_with_most(const cv::Mat& mask, int count, int height, int width,
                          std::mt19937_64& rng);

// The factors commands and recipes may ask `rescale` for (eval --resize, validation.resize).
inline constexpr double kMinRescale = 0.05, kMaxRescale = 8.0;

// All views and the ground truth resized by `factor` (disparity values times factor; the sparse
// ground truth by nearest neighbour, so no invalid pixel leaks into a valid one).
Sample rescale(const Sample& sample, double factor);

}  // namespace tristereo
