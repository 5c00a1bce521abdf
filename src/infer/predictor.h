#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "data/sample.h"
#include "model/tristereo_net.h"

namespace tristereo {

enum class Precision { kFp32, kBf16 };
// fp32 | bf16 | auto (bf16 where the CPU computes bf16 natively, else fp32).
Precision parse_precision(const std::string& name);
// bf16 on CPUs with AVX512-BF16 or AMX (oneDNN's native bf16 kernels), fp32 elsewhere, where bf16
// would be emulated and slower. bf16's accuracy cost is tested (predictor_test.cpp).
Precision native_precision();
const char* precision_name(Precision p);

// Seconds spent in each stage of one prediction.
struct PredictTimes {
  double prepare = 0, network = 0, total = 0;
};

// Runs a network on samples of any size: tensors in, padding and cropping by the network,
// optional bf16 autocast (oneDNN). Returns the Left view's wide-scale disparity (CV_32FC1).
// A binocular sample (the right image fed as middle) runs with ratio 1, since both "baselines"
// are then the same; triples with the network's own ratio.
class Predictor {
 public:
  Predictor(TriStereoNet net, Precision precision);

  cv::Mat predict(const Sample& sample, PredictTimes* times = nullptr);
  TriStereoNetImpl& net() { return *net_; }

 private:
  TriStereoNet net_;
  Precision precision_;
  double ratio_;  // of triples
};

}  // namespace tristereo
