#pragma once

#include <random>

#include <opencv2/core.hpp>

#include "data/sample.h"

namespace tristereo {

// Guided training (guide_volume): the share of micro-batches whose cost volumes are guided, and
// where their hints come from; the rest run without hints, so the network still works without.
struct HintTraining {
  double share = 0;  // 0: the paper's network, never guided
  // Of the guided micro-batches, those whose hints are tri-sgm's pixels of at least
  // min_confidence on the crop's own views (what inference gives it); the others sample the
  // labels at a density drawn uniformly from [density_min, density_max], with Gaussian noise and
  // a share of outliers (a LiDAR's hints, and hints that are wrong).
  double tri_sgm_share = 0.5;
  double min_confidence = 0.5;
  double density_min = 0.01, density_max = 0.7;
  double noise = 0.5, outliers = 0.05;

  bool enabled() const { return share > 0; }
  void validate() const;  // throws Error naming the bad field
};

// The hints of one training micro-batch's sample under `h` (its labels, or tri-sgm on its views
// at `ratio` over [0, maxdisp)); empty where the draw leaves it unguided. `guided` is the
// micro-batch's draw (all of its samples are guided or none, so that the batch stacks).
cv::Mat training_hints(const Sample& sample, const HintTraining& h, bool guided, double ratio,
                       int maxdisp, std::mt19937_64& rng);

}  // namespace tristereo
