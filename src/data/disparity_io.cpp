#include "data/disparity_io.h"

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"
#include "data/image_codec.h"
#include "data/pfm.h"

namespace tristereo {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  std::string tail = s.substr(s.size() - suffix.size());
  for (auto& c : tail) c = static_cast<char>(std::tolower(c));
  return tail == suffix;
}

cv::Mat decode_integer_map(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such disparity file");
  const std::vector<uint8_t> bytes = read_file_bytes(path);
  const cv::Mat raw = decode_image(bytes, path);
  if (raw.channels() != 1) {
    throw Error(path + ": disparity image has " + std::to_string(raw.channels()) +
                " channels, expected 1");
  }
  if (raw.depth() != CV_8U && raw.depth() != CV_16U) {
    throw Error(path + ": disparity image must be 8- or 16-bit");
  }
  return raw;
}

DisparityMap from_integers(const cv::Mat& raw, double divisor) {
  DisparityMap d;
  raw.convertTo(d.value, CV_32F, 1.0 / divisor);
  d.valid = raw > 0;
  d.valid /= 255;
  return d;
}

}  // namespace

DisparityMap read_disparity(const std::string& path, DisparityEncoding encoding, double scale) {
  if (encoding == DisparityEncoding::kAuto) {
    if (ends_with(path, ".pfm")) {
      encoding = DisparityEncoding::kPfm;
    } else {
      const cv::Mat raw = decode_integer_map(path);
      if (raw.depth() != CV_16U) {
        throw Error(path + ": 8-bit disparity needs its scale (e.g. Middlebury: value / scale)");
      }
      return from_integers(raw, 256.0);
    }
  }
  switch (encoding) {
    case DisparityEncoding::kPfm: {
      cv::Mat m = read_pfm(path);
      if (m.channels() != 1) {
        std::vector<cv::Mat> planes;
        cv::split(m, planes);
        m = planes[0];
      }
      DisparityMap d;
      d.value = m;
      d.valid = cv::Mat::zeros(m.size(), CV_8U);
      for (int r = 0; r < m.rows; ++r) {
        const float* v = m.ptr<float>(r);
        uint8_t* ok = d.valid.ptr<uint8_t>(r);
        for (int c = 0; c < m.cols; ++c) ok[c] = std::isfinite(v[c]) && v[c] > 0 ? 1 : 0;
      }
      d.value.setTo(0.0f, d.valid == 0);
      return d;
    }
    case DisparityEncoding::kKittiPng: {
      const cv::Mat raw = decode_integer_map(path);
      if (raw.depth() != CV_16U) throw Error(path + ": KITTI disparity must be a 16-bit PNG");
      return from_integers(raw, 256.0);
    }
    case DisparityEncoding::kScaled:
      if (!(scale > 0)) throw Error(path + ": disparity scale must be positive");
      return from_integers(decode_integer_map(path), scale);
    case DisparityEncoding::kAuto:
      break;
  }
  throw Error(path + ": unknown disparity encoding");
}

void write_disparity_pfm(const std::string& path, const DisparityMap& disparity) {
  cv::Mat out = disparity.value.clone();
  if (!disparity.valid.empty()) out.setTo(0.0f, disparity.valid == 0);
  write_pfm(path, out);
}

void write_disparity_kitti_png(const std::string& path, const DisparityMap& disparity) {
  cv::Mat scaled;
  disparity.value.convertTo(scaled, CV_32F, 256.0);
  cv::Mat out;
  scaled.convertTo(out, CV_16U);  // rounds and saturates
  if (!disparity.valid.empty()) out.setTo(0, disparity.valid == 0);
  const std::vector<uint8_t> bytes = encode_image(out, ".png", path);
  write_file_atomically(path, bytes.data(), bytes.size());
}

}  // namespace tristereo
