#include "classical/weighted_median.h"

#include <cstdint>
#include <string>

#include <opencv2/ximgproc/weighted_median_filter.hpp>

#include "core/error.h"

namespace tristereo {

namespace {

// ximgproc's filter clusters the guide's colours with draws from cv::theRNG(), so two calls on
// the same input differed (on a fifth of Art's pixels, by up to 40 px): the filter runs from a
// fixed state, and the caller's state is put back.
class FixedRngState {
 public:
  FixedRngState() : saved_(cv::theRNG().state) { cv::theRNG().state = 0x5eed5eedULL; }
  ~FixedRngState() { cv::theRNG().state = saved_; }
  FixedRngState(const FixedRngState&) = delete;
  FixedRngState& operator=(const FixedRngState&) = delete;

 private:
  uint64_t saved_;
};

}  // namespace

void WeightedMedianOptions::validate() const {
  if (radius < 0 || radius > 64) {
    throw Error("weighted median: radius " + std::to_string(radius) + " is not in [0, 64]");
  }
  if (!(sigma > 0) || sigma > 1000) {
    throw Error("weighted median: sigma " + std::to_string(sigma) + " is not in (0, 1000]");
  }
}

cv::Mat weighted_median_refine(const cv::Mat& disparity, const cv::Mat& guide,
                               const WeightedMedianOptions& o) {
  o.validate();
  if (disparity.type() != CV_32FC1) throw Error("weighted median: the disparity must be CV_32FC1");
  if (guide.size() != disparity.size() || (guide.type() != CV_32FC3 && guide.type() != CV_8UC3)) {
    throw Error("weighted median: the guide must be a 3-channel image of the disparity's size");
  }
  if (!o.enabled()) return disparity.clone();
  cv::Mat guide8 = guide;
  if (guide.type() == CV_32FC3) guide.convertTo(guide8, CV_8UC3, 255.0);
  const cv::Mat known = (disparity > 0) / 255;  // ximgproc reads a 0-1 mask
  cv::Mat out;
  {
    FixedRngState fixed;
    cv::ximgproc::weightedMedianFilter(guide8, disparity, out, o.radius, o.sigma,
                                       cv::ximgproc::WMF_EXP, known);
  }
  out.setTo(0, known == 0);
  return out;
}

}  // namespace tristereo
