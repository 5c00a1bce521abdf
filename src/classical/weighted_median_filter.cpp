#include "classical/weighted_median.h"

#include <mutex>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/weighted_median_filter.hpp>

#include "core/error.h"

// weighted_median_refine apart from the exact median (weighted_median.cpp): ximgproc loads
// OpenCV's codecs and GDAL with it, which the classical executable, using only the exact median,
// must not pay for at start-up.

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

cv::Mat weighted_median_refine(const cv::Mat& disparity, const cv::Mat& guide,
                               const WeightedMedianOptions& o, const cv::Mat& confidence) {
  o.validate();
  if (disparity.type() != CV_32FC1) throw Error("weighted median: the disparity must be CV_32FC1");
  if (guide.size() != disparity.size() || (guide.type() != CV_32FC3 && guide.type() != CV_8UC3)) {
    throw Error("weighted median: the guide must be a 3-channel image of the disparity's size");
  }
  if (!confidence.empty() &&
      (confidence.size() != disparity.size() || confidence.type() != CV_32FC1)) {
    throw Error("weighted median: the confidence must be CV_32FC1 of the disparity's size");
  }
  if (!o.enabled()) return disparity.clone();
  cv::Mat guide8 = guide;
  if (guide.type() == CV_32FC3) guide.convertTo(guide8, CV_8UC3, 255.0);
  const cv::Mat known = disparity > 0;
  const cv::Mat sources = !confidence.empty() && o.min_confidence > 0
                              ? cv::Mat(known & (confidence >= o.min_confidence))
                              : known;
  cv::Mat out;
  {
    // ximgproc's filter keeps scratch state in static variables (its colour clustering's table,
    // its necklace table's cursors): two filters at once, as two threads predicting with one
    // Python Predictor, changed each other's output (up to 16 px on thousands of pixels of a
    // Tsukuba crop, in 2 of 14 runs). One filter runs at a time in a process.
    static std::mutex one_at_a_time;
    const std::lock_guard<std::mutex> lock(one_at_a_time);
    FixedRngState fixed;
    cv::ximgproc::weightedMedianFilter(guide8, disparity, out, o.radius, o.sigma,
                                       cv::ximgproc::WMF_EXP, sources / 255);  // a 0-1 mask
  }
  // ximgproc gives 0 where a window has no source.
  disparity.copyTo(out, (out <= 0) | (known == 0));
  return out;
}

}  // namespace tristereo
