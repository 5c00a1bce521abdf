// libFuzzer target for the veto model parser (--matcher-veto-model reads any file a user names):
// any bytes give a model or an Error, never a crash or undefined behaviour, and a model that
// parses runs on a few pixels' features.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "infer/veto_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const tristereo::VetoModel model = tristereo::parse_veto_model(text, "fuzz.json");
    const cv::Mat features(4, tristereo::kVetoFeatureCount, CV_32FC1, cv::Scalar(0.5));
    const cv::Mat p = tristereo::veto_probability(model, features);
    if (p.rows != 4 || p.cols != 1) __builtin_trap();
  } catch (const tristereo::Error&) {
  }
  return 0;
}
