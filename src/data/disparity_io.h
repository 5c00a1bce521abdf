#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace tristereo {

// A disparity map with its validity: value CV_32FC1 (pixels), valid CV_8UC1 (1 = ground truth).
struct DisparityMap {
  cv::Mat value;
  cv::Mat valid;

  bool empty() const { return value.empty(); }
  DisparityMap crop(const cv::Rect& r) const { return {value(r).clone(), valid(r).clone()}; }
};

enum class DisparityEncoding {
  kAuto,      // .pfm -> kPfm, 16-bit PNG -> kKittiPng; 8-bit needs kScaled
  kPfm,       // float; non-finite or <= 0 is invalid
  kKittiPng,  // uint16 / 256, 0 = invalid
  kScaled,    // 8/16-bit PNG or PGM, value / scale (Middlebury), 0 = invalid
};

// Reads a disparity file; `scale` is the divisor of kScaled. Throws Error naming the file.
DisparityMap read_disparity(const std::string& path,
                            DisparityEncoding encoding = DisparityEncoding::kAuto,
                            double scale = 1.0);

// Float PFM, invalid pixels written as 0 (lossless for the valid ones).
void write_disparity_pfm(const std::string& path, const DisparityMap& disparity);

// KITTI uint16 PNG: round(d * 256), invalid 0; values above 255.996 are clamped.
void write_disparity_kitti_png(const std::string& path, const DisparityMap& disparity);

}  // namespace tristereo
