#pragma once

// The classical baseline: OpenCV's StereoSGBM on one pair of a triple, with fixed settings, so
// that every accuracy table measures the network and the baseline with the same code on the same
// pixels. Also a fast fallback for users (`tristereo infer --method sgbm`).

#include <string>

#include <opencv2/core.hpp>

namespace tristereo {

enum class SgbmPair {
  kWide,    // L-R: the wide scale directly
  kNarrow,  // L-M: its disparity times the ratio r
};
// "wide" | "narrow"; throws Error naming the value otherwise.
SgbmPair parse_sgbm_pair(const std::string& name);
const char* sgbm_pair_name(SgbmPair pair);

struct SgbmOptions {
  SgbmPair pair = SgbmPair::kNarrow;
  double ratio = 2.0;       // r = b_LR / b_LM, for the narrow pair
  int num_disparities = 0;  // of the matched pair, a multiple of 16 (sgbm_num_disparities)
  bool fill = true;         // holes filled by the background (fill_holes_with_background)
};

// The next multiple of 16 above 1.1 x `largest` (the largest disparity of the matched pair).
int sgbm_num_disparities(double largest);

// The Left view's disparity on the wide scale (CV_32FC1), from RGB views (CV_32FC3 in [0, 1]) of
// one size; `middle` empty for a stereo pair (then only kWide exists). StereoSGBM mode HH, block 5,
// P1 = 8 * 3 * 25, P2 = 32 * 3 * 25, uniqueness 10, speckle window 100 / range 32,
// disp12MaxDiff 1, pre-filter cap 63. Without `fill`, unmatched pixels are 0 (unknown).
cv::Mat sgbm_disparity(const cv::Mat& left, const cv::Mat& middle, const cv::Mat& right,
                       const SgbmOptions& options);

}  // namespace tristereo
