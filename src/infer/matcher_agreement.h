#pragma once

#include <opencv2/core.hpp>

#include "classical/tri_sgm.h"
#include "data/sample.h"

namespace tristereo {

// The network decides which surface a pixel lies on, the matching of the images where on it:
// wherever tri-sgm's disparity (valid, unfilled) lies within `max_difference` px of the
// network's, the pixel takes tri-sgm's value. The network's sub-pixel errors are its weakness on
// real images (a quarter-resolution cost volume: its errors below 1 px average 0.35 px on
// Tsukuba, tri-sgm's 0.19, docs/training.md); its gross errors are fewer than the matcher's
// where the matcher has none to check (holes, occlusions, untextured walls), so those pixels and
// every disagreement beyond the bound keep the network's value.
struct MatcherAgreement {
  // Wide-scale px; 0: off. 1 px keeps the network's every decision above the sub-pixel level
  // (on the 13 training sets: EPE 1.132 -> 1.074 px, D1 5.90 -> 5.92 %; wider bounds lower the
  // EPE further but let the matcher overrule the network, docs/training.md).
  double max_difference = 1.0;
  static constexpr double kMaxDifference = 16.0;
  // tri-sgm's pixels of at least this confidence take its value whatever the network's (0: off):
  // where the matcher kept a pixel (its left-right check, its filters), the matching of the
  // images outranks the network, which then decides only tri-sgm's holes. On the four validation
  // sets (eval --method net --matcher-trust C, mean over images, EPE / D1 %) every lower
  // threshold was better: 1.225 / 5.66 at 0.3, 1.173 / 5.12 at 0.01 (pair mode 2.253 / 11.17 and
  // 2.209 / 10.65); on the 13 training sets, which the network was trained on, 0.3 had the lowest
  // EPE (docs/training.md, "A learned last stage"). 0.01 takes nearly every pixel tri-sgm keeps.
  double trust_confidence = 0.01;

  // A bound of 0 turns the whole step off, the trusted pixels with it: the network's own output.
  bool enabled() const { return max_difference > 0; }
  void validate() const;  // throws Error naming the bound
};

// tri-sgm's options for checking the `network` disparity of `sample`: both pairs of a triple at
// `ratio`, the wide pair of a stereo pair; the range just above the network's largest disparity.
TriSgmOptions agreement_matcher_options(const Sample& sample, const cv::Mat& network, double ratio,
                                        const MatcherAgreement& agreement, int threads);

// `network` (CV_32FC1) with `matcher`'s value where that is valid (> 0) and within the bound, and
// where its `confidence` (CV_32FC1; needed with trust_confidence > 0) reaches trust_confidence.
cv::Mat take_agreeing(const cv::Mat& network, const cv::Mat& matcher,
                      const MatcherAgreement& agreement, const cv::Mat& confidence = {});

// Both: tri-sgm on the sample's views, then take_agreeing.
cv::Mat agree_with_matcher(const Sample& sample, const cv::Mat& network, double ratio,
                           const MatcherAgreement& agreement, int threads);

}  // namespace tristereo
