#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace tristereo {

// How integer pixels become [0, 1] floats.
enum class PixelScaling {
  kFullRange,  // 8-bit / 255, 16-bit / 65535
  kMinMax,     // per image: min-max stretched to 8 bit, then / 255 (the EISATS loaders)
};

// Reads PNG (8/16-bit), PGM/PPM (8/16-bit), JPEG: grey, RGB or RGBA (alpha dropped). Returns a
// CV_32FC3 image in RGB order with values in [0, 1]; grey is replicated to the three channels.
// Throws Error naming the file: missing, unreadable or truncated, unsupported depth or channels.
cv::Mat read_image(const std::string& path, PixelScaling scaling = PixelScaling::kFullRange);
// The view of pixels as read_image_as_stored gives them (8 or 16 bit, grey, BGR or BGRA): a
// decoded video frame, an image read elsewhere.
cv::Mat view_from_pixels(const cv::Mat& raw, PixelScaling scaling = PixelScaling::kFullRange);
// The same checks, the pixels as stored: 8 or 16 bit, grey, BGR or BGRA (OpenCV's order).
cv::Mat read_image_as_stored(const std::string& path);

// Writes an RGB image (CV_32FC3 in [0, 1], or CV_8UC3 RGB) or a grey one as 8-bit PNG, atomically.
void write_png(const std::string& path, const cv::Mat& image);
// Writes pixels as read_image_as_stored gives them (8 or 16 bit, OpenCV's channel order) in the
// format the extension names, atomically: whole or absent, never half written.
void write_image_as_stored(const std::string& path, const cv::Mat& image);

// Views given together must share one size; throws Error naming both files otherwise.
void check_same_size(const cv::Mat& a, const std::string& a_name, const cv::Mat& b,
                     const std::string& b_name);

}  // namespace tristereo
