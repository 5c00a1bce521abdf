#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "data/sample.h"
#include "model/tristereo_net.h"

namespace tristereo {

enum class Precision { kFp32, kBf16 };
Precision parse_precision(const std::string& name);  // fp32 | bf16

// Seconds spent in each stage of one prediction.
struct PredictTimes {
  double prepare = 0, network = 0, total = 0;
};

// Runs a network on samples of any size: tensors in, padding and cropping by the network,
// optional bf16 autocast (oneDNN). Returns the Left view's wide-scale disparity (CV_32FC1).
class Predictor {
 public:
  Predictor(TriStereoNet net, Precision precision);

  cv::Mat predict(const Sample& sample, PredictTimes* times = nullptr);
  TriStereoNetImpl& net() { return *net_; }

 private:
  TriStereoNet net_;
  Precision precision_;
};

}  // namespace tristereo
