#include "classical/sgbm.h"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "classical/hole_fill.h"
#include "core/error.h"
#include "core/image_limits.h"

namespace tristereo {

SgbmPair parse_sgbm_pair(const std::string& name) {
  if (name == "wide") return SgbmPair::kWide;
  if (name == "narrow") return SgbmPair::kNarrow;
  throw Error("SGBM pair '" + name + "': expected wide or narrow");
}

const char* sgbm_pair_name(SgbmPair pair) { return pair == SgbmPair::kWide ? "wide" : "narrow"; }

int sgbm_num_disparities(double largest) {
  const int n = static_cast<int>(std::floor(1.1 * std::max(largest, 0.0) / 16.0) + 1) * 16;
  return n;
}

namespace {

cv::Mat to_8bit(const cv::Mat& rgb) {
  cv::Mat out;
  rgb.convertTo(out, CV_8UC3, 255.0);
  return out;
}

}  // namespace

cv::Mat sgbm_disparity(const cv::Mat& left, const cv::Mat& middle, const cv::Mat& right,
                       const SgbmOptions& o) {
  if (o.num_disparities <= 0 || o.num_disparities % 16 != 0) {
    throw Error("SGBM: the number of disparities must be a positive multiple of 16, got " +
                std::to_string(o.num_disparities));
  }
  if (!(o.ratio >= 1)) throw Error("SGBM: the baseline ratio must be at least 1");
  check_image_side(left.cols, left.rows, "SGBM");
  const bool narrow = o.pair == SgbmPair::kNarrow && !middle.empty();
  const int block = 5, channels = 3;
  auto sgbm = cv::StereoSGBM::create(0, o.num_disparities, block, 8 * channels * block * block,
                                     32 * channels * block * block, 1, 63, 10, 100, 32,
                                     cv::StereoSGBM::MODE_HH);
  cv::Mat raw;
  sgbm->compute(to_8bit(left), to_8bit(narrow ? middle : right), raw);
  cv::Mat d;
  raw.convertTo(d, CV_32F, 1.0 / 16.0);              // fixed point, 4 fractional bits
  cv::threshold(d, d, 0.0, 0.0, cv::THRESH_TOZERO);  // unmatched (-1) and 0 -> unknown
  if (o.fill) fill_holes_with_background(d);
  if (narrow) d *= o.ratio;
  return d;
}

}  // namespace tristereo
