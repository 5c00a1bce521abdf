#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "classical/weighted_median.h"
#include "data/sample.h"
#include "model/precision.h"
#include "model/tristereo_net.h"

namespace tristereo {

// Seconds spent in each stage of one prediction.
struct PredictTimes {
  double prepare = 0, network = 0, refine = 0, total = 0;
};

// Runs a network on samples of any size: tensors in, padding and cropping by the network,
// optional bf16 autocast (oneDNN). Returns the Left view's wide-scale disparity (CV_32FC1).
// A binocular sample (the right image fed as middle) runs with ratio 1, since both "baselines"
// are then the same; triples with `triple_ratio` (default: the network's own). The disparity is
// refined by the weighted median under the Left view (`set_refinement`; on by default, off for
// the trainer's validation, which measures the network alone). The one way from a sample to a
// prediction: inference, evaluation and the trainer's validation.
class Predictor {
 public:
  Predictor(TriStereoNet net, Precision precision);
  Predictor(TriStereoNet net, Precision precision, double triple_ratio);

  // With `confidence`, also the network's confidence per pixel (CV_32FC1 in [0, 1]: the
  // probability mass within confidence_radius px of the estimate).
  cv::Mat predict(const Sample& sample, PredictTimes* times = nullptr,
                  cv::Mat* confidence = nullptr);
  TriStereoNetImpl& net() { return *net_; }
  void set_confidence_radius(double radius);
  double confidence_radius() const { return confidence_radius_; }
  void set_refinement(const WeightedMedianOptions& refinement);  // validated here
  const WeightedMedianOptions& refinement() const { return refinement_; }

 private:
  TriStereoNet net_;
  Precision precision_;
  double ratio_;  // of triples
  double confidence_radius_ = kDefaultConfidenceRadius;
  WeightedMedianOptions refinement_;

 public:
  // px, wide scale; of 1, 2, 4, 8 and 16 px, 8 ranked the errors best on the validation sets
  // (sparsification areas 2.61, 2.16, 1.49, 1.36, 2.08 px; the oracle 0.71).
  static constexpr double kDefaultConfidenceRadius = 8.0;
};

}  // namespace tristereo
