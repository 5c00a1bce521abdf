#pragma once

// Edge-aware refinement of a disparity map: each pixel takes the weighted median of the
// disparities in its (2r + 1)^2 window, a neighbour weighing exp(-|I_p - I_q|^2 / (2 sigma^2))
// by its colour difference to the pixel in the guide (the Left view), as in Ma et al.'s
// weighted-median stereo refinement (ICCV 2013). The network regresses disparity from a cost
// volume at a quarter of the resolution, so its depth edges are spread over several pixels and
// thin structures fattened; the median moves each edge to the Left image's colour edge. OpenCV's
// constant-time filter (ximgproc, Zhang et al. 2014) does the work; it takes the values at 256
// levels of the map's range (0.5 px at 128 px), which cost 0.003 px on the training sets against
// keeping each pixel's own value where the median falls within a level of it.

#include <opencv2/core.hpp>

namespace tristereo {

struct WeightedMedianOptions {
  // Chosen on the network's output on the 13 training sets of configs/bundled_real.json (never the
  // validation or test sets; docs/training.md): radius 12, sigma 20 gave 1.198 px / 6.72 % there
  // against 1.328 / 7.40 unfiltered (radius 7: 1.231 / 6.84; sigma 10 or 40 worse).
  int radius = 12;      // window (2 radius + 1)^2 px; 0: off
  double sigma = 20.0;  // colour difference (8-bit levels) at which a weight falls to e^-1/2
  // With a confidence map (weighted_median_refine): the pixels below it count in no window, so
  // that the unsure ones (occlusions, edges) take their values from sure neighbours of their
  // colour; 0: every known pixel counts. On the network's output on the same training sets,
  // trinocular / pair mode, of 0, 0.3, 0.5, 0.7: 1.163 / 6.76 and 1.925 / 11.30 at 0, 1.161 /
  // 6.64 and 1.915 / 10.96 at 0.5; 0.7 cost pair mode's EPE (2.010). weighted_median_exact has
  // none.
  double min_confidence = 0.5;

  static constexpr int kMaxRadius = 64;
  static constexpr double kMinSigma = 0.1, kMaxSigma = 1000.0;

  static WeightedMedianOptions off() { return {0, 20.0, 0.0}; }
  bool enabled() const { return radius > 0; }
  void validate() const;  // throws Error naming the bad field
};

// `disparity` (CV_32FC1) filtered under `guide` (the Left view: CV_32FC3 in [0, 1] or CV_8UC3, of
// the same size). Pixels <= 0 (unknown) neither count in a window nor change; off: a copy. With
// `confidence` (CV_32FC1, the disparity's size), pixels below options.min_confidence count in no
// window; a pixel whose window has none that counts keeps its value.
cv::Mat weighted_median_refine(const cv::Mat& disparity, const cv::Mat& guide,
                               const WeightedMedianOptions& options,
                               const cv::Mat& confidence = cv::Mat());

// Which code computes weighted_median_exact: the fastest the CPU runs (AVX-512 BW where it has
// it), or the portable one (GCC's vector extensions), which the tests hold to the same results.
enum class MedianKernel { kBest, kPortable };

// The same median computed exactly, for windows up to 15 x 15 (radius <= 7) under a grey guide
// (CV_8UC1, the disparity's size), rows on `threads` threads: the weights are taken in 1/4096
// (integers, so that the cumulative weight is exact), and the lowest value whose cumulative
// weight reaches half the total is found by a search over the window's values in steps of 1/256
// px (coarser above 128 px; in vector registers, a pass over the window a threshold), then among
// the values of that step.
// tri-sgm's median (TriSgmOptions::median_sigma): its disparities need no quantisation, and
// OpenCV's constant-time filter costs more than the whole matcher at that size.
// Only the pixels where `where` (CV_8UC1, if given) is non-zero are filtered; the others keep
// their value.
cv::Mat weighted_median_exact(const cv::Mat& disparity, const cv::Mat& grey_guide,
                              const WeightedMedianOptions& options, int threads,
                              const cv::Mat& where = cv::Mat(),
                              MedianKernel kernel = MedianKernel::kBest);

}  // namespace tristereo
