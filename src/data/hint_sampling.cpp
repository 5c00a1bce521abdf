#include "data/hint_sampling.h"

#include <algorithm>

#include <fmt/format.h>

#include "core/error.h"

namespace tristereo {

void HintSampling::validate() const {
  if (!(density >= 0 && density <= 1)) {
    throw Error(fmt::format("hints: the density must be in [0, 1], got {}", density));
  }
  if (!(noise >= 0 && noise <= 64)) {
    throw Error(fmt::format("hints: the noise must be in [0, 64] px, got {}", noise));
  }
  if (!(outliers >= 0 && outliers <= 1)) {
    throw Error(fmt::format("hints: the outlier share must be in [0, 1], got {}", outliers));
  }
  if (!(maxdisp >= 1)) throw Error(fmt::format("hints: maxdisp must be >= 1, got {}", maxdisp));
}

cv::Mat sample_hints(const DisparityMap& disparity, const HintSampling& s, std::mt19937_64& rng) {
  s.validate();
  CV_Assert(disparity.value.type() == CV_32FC1 && disparity.valid.type() == CV_8UC1);
  cv::Mat hints = cv::Mat::zeros(disparity.value.size(), CV_32F);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, s.noise > 0 ? s.noise : 1);
  const double hi = s.maxdisp - 1e-3;
  for (int y = 0; y < hints.rows; ++y) {
    const float* d = disparity.value.ptr<float>(y);
    const uint8_t* v = disparity.valid.ptr<uint8_t>(y);
    float* h = hints.ptr<float>(y);
    for (int x = 0; x < hints.cols; ++x) {
      if (!v[x] || !(d[x] > 0) || u(rng) >= s.density) continue;
      double value = d[x];
      if (s.outliers > 0 && u(rng) < s.outliers) {
        value = u(rng) * hi;
      } else if (s.noise > 0) {
        value += noise(rng);
      }
      h[x] = static_cast<float>(std::clamp(value, 1e-3, hi));
    }
  }
  return hints;
}

}  // namespace tristereo
