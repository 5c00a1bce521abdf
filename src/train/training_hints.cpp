#include "train/training_hints.h"

#include <ATen/Parallel.h>
#include <fmt/format.h>

#include "core/error.h"
#include "data/hint_sampling.h"
#include "infer/guide_hints.h"

namespace tristereo {

void HintTraining::validate() const {
  auto share_of = [](const char* name, double v) {
    if (!(v >= 0 && v <= 1)) throw Error(fmt::format("{} must be in [0, 1], got {}", name, v));
  };
  share_of("share", share);
  share_of("tri_sgm_share", tri_sgm_share);
  share_of("min_confidence", min_confidence);
  share_of("outliers", outliers);
  if (!(density_min >= 0 && density_min <= density_max && density_max <= 1)) {
    throw Error(fmt::format("density must be [min, max] with 0 <= min <= max <= 1, got [{}, {}]",
                            density_min, density_max));
  }
  if (!(noise >= 0 && noise <= 64)) {
    throw Error(fmt::format("noise must be in [0, 64] px, got {}", noise));
  }
}

cv::Mat training_hints(const Sample& sample, const HintTraining& h, bool guided, double ratio,
                       int maxdisp, std::mt19937_64& rng) {
  if (!guided) return {};
  std::uniform_real_distribution<double> u(0, 1);
  if (u(rng) < h.tri_sgm_share) {
    return tri_sgm_hints(sample, sample.ratio(ratio), maxdisp, h.min_confidence,
                         at::get_num_threads());
  }
  if (!sample.has_ground_truth()) throw Error(sample.id + ": guided steps need labels");
  HintSampling s;
  s.density = h.density_min + (h.density_max - h.density_min) * u(rng);
  s.noise = h.noise;
  s.outliers = h.outliers;
  s.maxdisp = maxdisp;
  return sample_hints(sample.disparity, s, rng);
}

}  // namespace tristereo
