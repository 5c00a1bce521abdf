#pragma once

#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "classical/weighted_median.h"
#include "data/sample.h"
#include "infer/guide_hints.h"
#include "infer/matcher_agreement.h"
#include "model/precision.h"
#include "model/tristereo_net.h"

namespace tristereo {

// Seconds spent in each stage of one prediction (refine: the weighted median and the matcher's
// agreement), and the factor its views were upscaled by.
struct PredictTimes {
  double prepare = 0, network = 0, refine = 0, total = 0;
  double upscale = 1;
  double memory_estimate = 0;  // bytes at the peak of the largest network run, estimated
};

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
  // Where a first estimate's 99th percentile p leaves target * maxdisp / p >= kMinUpscale, the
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

  void validate() const;  // throws Error naming the setting
  // The network alone, as the trainer validates it: no refinement, no upscaling, no agreement,
  // the soft-argmin over all levels; hints as given.
  static PredictorSettings network_alone(const HintOptions& hints = {});
};

// Runs a network on samples of any size: tensors in, padding and cropping by the network,
// optional bf16 autocast (oneDNN). Returns the Left view's wide-scale disparity (CV_32FC1).
// A binocular sample (the right image fed as middle) runs with ratio 1, since both "baselines"
// are then the same; triples with the predictor's triple ratio. Then, as its PredictorSettings
// say: views whose disparities use little of the network's range are upscaled and run again
// (the network was trained on disparities up to about its maxdisp, at a quarter of the
// resolution in its cost volume, and small images with small disparities, Tsukuba's 384 x 288
// or the validation sets resized, get a few cost-volume cells per object); the disparity is
// refined by the weighted median under the Left view; last, tri-sgm's values replace the
// network's where the two agree. The one way from a sample to a prediction: inference,
// evaluation and the trainer's validation.
class Predictor {
 public:
  // Triples run with `triple_ratio` (0: the network's own).
  Predictor(TriStereoNet net, Precision precision, const PredictorSettings& settings = {},
            double triple_ratio = 0);

  // With `confidence`, also the network's confidence per pixel (CV_32FC1 in [0, 1]: the
  // probability mass within confidence_radius px of the sample's scale of the estimate).
  // `between_stages` (optional) runs between the stages (hints, each network run, refinement,
  // agreement): an exception it throws ends the prediction there (Python's Ctrl-C).
  cv::Mat predict(const Sample& sample, PredictTimes* times = nullptr,
                  cv::Mat* confidence = nullptr, const std::function<void()>& between_stages = {});
  TriStereoNetImpl& net() { return *net_; }
  // Binocular samples (the right image fed as middle) run on `pair` from then on: weights trained
  // for that deployment alone; triples keep the network given at construction. Its maxdisp must
  // be the same (errors otherwise).
  void set_pair_network(TriStereoNet pair);
  bool has_pair_network() const { return !pair_net_.is_empty(); }
  void set_settings(const PredictorSettings& settings);  // validated here
  const PredictorSettings& settings() const { return settings_; }

 private:
  TriStereoNet net_;
  TriStereoNet pair_net_{nullptr};
  Precision precision_;
  double ratio_;  // of triples
  PredictorSettings settings_;

  // On `sample` upscaled by `scale` (the confidence radius scaled with it), guided by `hints`
  // (at the sample's size; empty: none).
  cv::Mat run_network(const Sample& sample, double scale, const cv::Mat& hints, cv::Mat* confidence,
                      double* prepare);
  // The hints of `sample` under settings_.hints (empty: none); `matcher` receives tri-sgm's result
  // where it made them.
  cv::Mat sample_hints(const Sample& sample, TriSgmResult* matcher) const;
  double upscale_factor(const cv::Mat& disparity, cv::Size size, double budget) const;
  // The baseline ratio `sample` runs at: 1 for a stereo pair (both "baselines" the same), the
  // triple ratio otherwise.
  double ratio_of(const Sample& sample) const { return sample.ratio(ratio_); }

 public:
  static constexpr double kMinUpscale = 1.25, kMaxUpscale = 4.0, kMaxUpscaledPixels = 4e6;
  // Views smaller than this (either side, px) are refused: the hourglass's coarsest cell is 16
  // px, so below it the network sees less than one cell and returns a confident guess.
  static constexpr int kMinSide = 16;
};

}  // namespace tristereo
