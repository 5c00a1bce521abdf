#pragma once

// Sparse hints drawn from a dense or semi-dense disparity (ground truth, proxy labels): what a
// LiDAR or a confident matcher would give the network, with its noise and its outliers. The
// training steps that teach the network to follow hints, and eval's measurement of what hints of
// a given density buy.

#include <random>

#include <opencv2/core.hpp>

#include "data/disparity_io.h"

namespace tristereo {

struct HintSampling {
  double density = 0.05;  // share of the valid pixels kept, in [0, 1]
  double noise = 0.0;     // px, standard deviation of Gaussian noise added to each hint
  double outliers = 0.0;  // share of the kept hints replaced by a uniform value in (0, maxdisp)
  double maxdisp = 192;   // wide-scale px

  void validate() const;  // throws Error naming the bad field
};

// CV_32FC1 hints at the disparity's size: each valid pixel kept with probability `density`, its
// value perturbed as above (and kept inside (0, maxdisp)); 0 elsewhere.
cv::Mat sample_hints(const DisparityMap& disparity, const HintSampling& sampling,
                     std::mt19937_64& rng);

}  // namespace tristereo
