#include "infer/predictor.h"

#include <chrono>

#include "core/error.h"
#include "data/batch.h"
#include "model/autocast.h"

namespace tristereo {

Precision parse_precision(const std::string& name) {
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  if (name == "auto") return native_precision();
  throw Error("precision '" + name + "': expected fp32, bf16 or auto");
}

Precision native_precision() {
  __builtin_cpu_init();
  const bool native_bf16 =
      __builtin_cpu_supports("avx512bf16") || __builtin_cpu_supports("amx-bf16");
  return native_bf16 ? Precision::kBf16 : Precision::kFp32;
}

const char* precision_name(Precision p) { return p == Precision::kBf16 ? "bf16" : "fp32"; }

Predictor::Predictor(TriStereoNet net, Precision precision)
    : net_(std::move(net)), precision_(precision), ratio_(net_->config().ratio) {
  net_->eval();
}

cv::Mat Predictor::predict(const Sample& sample, PredictTimes* times) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const Batch b = make_batch({sample});
  net_->set_ratio(sample.binocular ? 1.0 : ratio_);
  const auto t1 = clock::now();
  torch::Tensor disp;
  {
    Bf16Autocast autocast(precision_ == Precision::kBf16);
    disp = net_->predict(b.left, b.middle, b.right);
  }
  cv::Mat out = tensor_to_mat(disp[0]);
  const auto t2 = clock::now();
  if (times) {
    times->prepare = std::chrono::duration<double>(t1 - t0).count();
    times->network = std::chrono::duration<double>(t2 - t1).count();
    times->total = std::chrono::duration<double>(t2 - t0).count();
  }
  return out;
}

}  // namespace tristereo
