#include "data/image_io.h"

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "data/image_codec.h"

namespace tristereo {

namespace {
std::string size_string(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

// libjpeg decodes a JPEG cut short with a warning and fills the missing rows with grey, which
// would pass as an image: a whole one ends with the end-of-image marker (FF D9), at most followed
// by a little padding.
bool truncated_jpeg(const std::vector<uint8_t>& bytes) {
  if (bytes.size() < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8 || bytes[2] != 0xFF) return false;
  const uint8_t end_of_image[] = {0xFF, 0xD9};
  const auto tail = bytes.end() - static_cast<std::ptrdiff_t>(std::min<size_t>(bytes.size(), 4098));
  return std::search(tail, bytes.end(), std::begin(end_of_image), std::end(end_of_image)) ==
         bytes.end();
}

}  // namespace

cv::Mat read_image_as_stored(const std::string& path) {
  require_regular_file(path, "image file");
  const std::vector<uint8_t> bytes = read_file_bytes(path);
  if (bytes.empty()) throw Error(path + ": an empty file (0 bytes), not an image");
  if (truncated_jpeg(bytes)) {
    throw Error(path + ": a JPEG cut short (no end-of-image marker): its lower rows are missing");
  }
  return decode_image(bytes, path);
}

cv::Mat view_from_pixels(const cv::Mat& raw, PixelScaling scaling) {
  const int channels = raw.channels();
  cv::Mat grey_or_bgr = raw;
  if (channels == 4) cv::cvtColor(raw, grey_or_bgr, cv::COLOR_BGRA2BGR);
  cv::Mat scaled;
  if (scaling == PixelScaling::kMinMax) {
    cv::Mat eight;
    cv::normalize(grey_or_bgr, eight, 0, 255, cv::NORM_MINMAX, CV_8U);
    eight.convertTo(scaled, CV_32F, 1.0 / 255.0);
  } else {
    grey_or_bgr.convertTo(scaled, CV_32F, raw.depth() == CV_8U ? 1.0 / 255.0 : 1.0 / 65535.0);
  }
  cv::Mat rgb;
  cv::cvtColor(scaled, rgb, scaled.channels() == 1 ? cv::COLOR_GRAY2RGB : cv::COLOR_BGR2RGB);
  return rgb;
}

cv::Mat read_image(const std::string& path, PixelScaling scaling) {
  return view_from_pixels(read_image_as_stored(path), scaling);
}

void write_png(const std::string& path, const cv::Mat& image) {
  cv::Mat eight;
  if (image.depth() == CV_8U) {
    eight = image;
  } else {
    image.convertTo(eight, CV_8U, 255.0);
  }
  cv::Mat out = eight;
  if (eight.channels() == 3) cv::cvtColor(eight, out, cv::COLOR_RGB2BGR);
  const std::vector<uint8_t> bytes = encode_image(out, ".png", path);
  write_file_atomically(path, bytes.data(), bytes.size());
}

void write_image_as_stored(const std::string& path, const cv::Mat& image) {
  const std::vector<uint8_t> bytes =
      encode_image(image, std::filesystem::path(path).extension().string(), path);
  write_file_atomically(path, bytes.data(), bytes.size());
}

void check_same_size(const cv::Mat& a, const std::string& a_name, const cv::Mat& b,
                     const std::string& b_name) {
  if (a.size() != b.size()) {
    throw Error("views differ in size: " + a_name + " is " + size_string(a) + ", " + b_name +
                " is " + size_string(b));
  }
}

}  // namespace tristereo
