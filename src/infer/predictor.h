#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "data/sample.h"
#include "model/precision.h"
#include "model/tristereo_net.h"

namespace tristereo {

// Seconds spent in each stage of one prediction.
struct PredictTimes {
  double prepare = 0, network = 0, total = 0;
};

// Runs a network on samples of any size: tensors in, padding and cropping by the network,
// optional bf16 autocast (oneDNN). Returns the Left view's wide-scale disparity (CV_32FC1).
// A binocular sample (the right image fed as middle) runs with ratio 1, since both "baselines"
// are then the same; triples with `triple_ratio` (default: the network's own). The one way
// from a sample to a prediction: inference, evaluation and the trainer's validation.
class Predictor {
 public:
  Predictor(TriStereoNet net, Precision precision);
  Predictor(TriStereoNet net, Precision precision, double triple_ratio);

  cv::Mat predict(const Sample& sample, PredictTimes* times = nullptr);
  TriStereoNetImpl& net() { return *net_; }

 private:
  TriStereoNet net_;
  Precision precision_;
  double ratio_;  // of triples
};

}  // namespace tristereo
