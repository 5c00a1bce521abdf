#pragma once

// The settings of a prediction (infer/predictor.h), apart from the Predictor so that the command
// line's options know them without LibTorch.

#include <string>

#include "classical/weighted_median.h"
#include "infer/guide_hints.h"
#include "infer/matcher_agreement.h"
#include "infer/veto_model.h"

namespace tristereo {

// Every setting of a prediction besides the networks and their precision: the one struct that
// the command line's infer and eval, the Python module and the trainer's validation fill in.
struct PredictorSettings {
  // px, wide scale; of 1, 2, 4, 8 and 16 px, 8 ranked the errors best on the validation sets
  // (sparsification areas 2.61, 2.16, 1.49, 1.36, 2.08 px; the oracle 0.71).
  static constexpr double kDefaultConfidenceRadius = 8.0;
  // px; chosen on the 13 training sets (docs/training.md, "The estimate near the mode").
  static constexpr double kDefaultEstimateRadius = 8.0;
  // Of 0.7, 0.8 and 0.9, 0.8 gave the lowest mean EPE over the validation sets at full (half
  // Middlebury) size and resized by 0.5 (docs/training.md): 1.528 and 0.831 px against 1.570 and
  // 1.337 without.
  static constexpr double kDefaultUpscaleTarget = 0.8;

  // The confidence per pixel: the probability mass within this many px (> 0) of the sample's
  // scale of the estimate.
  double confidence_radius = kDefaultConfidenceRadius;
  // The network's estimate: the mean of its distribution within this many px of the most
  // probable disparity (TriStereoNetImpl::predict's estimate_radius; >= 0, 0: the soft-argmin
  // over all levels, as trained). In the network's pixels, upscaled views' where they are: the
  // window is about the distribution's modes, which its cost volume's levels space, whereas the
  // confidence radius is about the error in the sample's pixels.
  double estimate_radius = kDefaultEstimateRadius;
  // The weighted median under the Left view (on by default; its windows count only the pixels
  // of confidence >= its min_confidence).
  WeightedMedianOptions refinement;
  // Where a first estimate's 99th percentile p (tri-sgm's disparity where the hints or the
  // agreement run it, else the network's own) leaves target * maxdisp / p >= kMinUpscale, the
  // views are resized by that factor (rounded down to 1/8; at most kMaxUpscale and
  // kMaxUpscaledPixels), the network runs on them and its disparity is resized back (area) and
  // divided by the factor (the confidence resized with it); the refinement then runs at the
  // sample's size. 0: off; else in (0, 1].
  double upscale_target = kDefaultUpscaleTarget;
  // After the refinement, tri-sgm on the sample's views gives its value to every pixel where it
  // agrees with the network's within the bound (agree_with_matcher; on by default).
  MatcherAgreement agreement;
  // Where the network's guiding hints come from (none by default): tri-sgm's confident pixels on
  // the sample's views over the network's range, or the sample's own `hints` (an error where it
  // has none). Where tri-sgm gave the hints, the agreement reuses its disparity.
  HintOptions hints;
  // The memory a prediction keeps within (MB; 0: what the machine has free, or its cgroup's
  // limit): a run whose estimate (memory_estimate.h) exceeds it is refused before allocating, and
  // the upscaling is held to a factor whose run fits.
  double max_memory_mb = 0;
  // The learned vetoes of the agreement, as front ends name them: "none", "bundled" or a file
  // (infer/veto_model.h; read into agreement.veto_model and pair_veto_model by loaded()).
  std::string veto_model = kDefaultVetoModel;
  std::string pair_veto_model = kDefaultPairVetoModel;

  void validate() const;  // throws Error naming the setting
  // These settings with the agreement's veto models read from veto_model and pair_veto_model
  // (an Error naming a file that cannot be read).
  PredictorSettings loaded() const;
  // The network alone, as the trainer validates it: no refinement, no upscaling, no agreement,
  // the soft-argmin over all levels; hints as given.
  static PredictorSettings network_alone(const HintOptions& hints = {});
};

}  // namespace tristereo
