#pragma once

// Portable Float Map: "PF" (3 channels) or "Pf" (1 channel), width and height, a scale whose sign
// gives the byte order (negative: little-endian), then float rows from the bottom up.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace tristereo {

// Parses PFM bytes into a CV_32FC1 or CV_32FC3 (RGB order) matrix with rows top-down. `name` is
// used in error messages (the file, usually).
cv::Mat parse_pfm(const uint8_t* data, size_t size, const std::string& name);

cv::Mat read_pfm(const std::string& path);

// Writes CV_32FC1 / CV_32FC3 RGB (little-endian unless `big_endian`), atomically.
void write_pfm(const std::string& path, const cv::Mat& image, bool big_endian = false);

}  // namespace tristereo
