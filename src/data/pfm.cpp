#include "data/pfm.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "core/error.h"
#include "core/file_util.h"

namespace tristereo {

namespace {

bool host_is_little_endian() {
  const uint16_t one = 1;
  uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// Reads one whitespace-delimited header token; PFM headers are ASCII.
std::string header_token(const uint8_t* data, size_t size, size_t& pos, const std::string& name,
                         const char* what) {
  while (pos < size && std::isspace(data[pos])) ++pos;
  std::string token;
  while (pos < size && !std::isspace(data[pos]) && token.size() < 32) {
    token.push_back(static_cast<char>(data[pos++]));
  }
  if (token.empty()) throw Error(name + ": PFM header ends before the " + what);
  return token;
}

int64_t parse_dimension(const std::string& token, const std::string& name, const char* what) {
  char* end = nullptr;
  const long long v = std::strtoll(token.c_str(), &end, 10);
  if (*end != '\0' || v <= 0 || v > (1 << 16)) {
    throw Error(name + ": PFM " + what + " '" + token + "' is not a positive integer <= 65536");
  }
  return v;
}

}  // namespace

cv::Mat parse_pfm(const uint8_t* data, size_t size, const std::string& name) {
  size_t pos = 0;
  const std::string magic = header_token(data, size, pos, name, "magic");
  int channels = 0;
  if (magic == "PF")
    channels = 3;
  else if (magic == "Pf")
    channels = 1;
  else
    throw Error(name + ": not a PFM file (magic '" + magic.substr(0, 8) + "', expected PF or Pf)");
  const int64_t width =
      parse_dimension(header_token(data, size, pos, name, "width"), name, "width");
  const int64_t height =
      parse_dimension(header_token(data, size, pos, name, "height"), name, "height");
  const std::string scale_token = header_token(data, size, pos, name, "scale");
  char* end = nullptr;
  const double scale = std::strtod(scale_token.c_str(), &end);
  if (*end != '\0' || scale == 0.0 || !std::isfinite(scale)) {
    throw Error(name + ": PFM scale '" + scale_token + "' is not a non-zero number");
  }
  // Exactly one whitespace byte separates the header from the data.
  if (pos >= size || !std::isspace(data[pos])) throw Error(name + ": PFM header is not terminated");
  ++pos;
  const size_t row_bytes = static_cast<size_t>(width) * channels * sizeof(float);
  const size_t need = row_bytes * static_cast<size_t>(height);
  if (size - pos < need) {
    throw Error(name + ": truncated PFM: " + std::to_string(width) + "x" + std::to_string(height) +
                "x" + std::to_string(channels) + " needs " + std::to_string(need) +
                " data bytes, file has " + std::to_string(size - pos));
  }
  if (size - pos > need) {
    // Another size than the header's (or two maps in one file): which part is meant is unknown.
    throw Error(name + ": PFM has " + std::to_string(size - pos - need) + " bytes after its " +
                std::to_string(width) + "x" + std::to_string(height) + "x" +
                std::to_string(channels) + " data: not the size its header gives");
  }
  const bool file_little = scale < 0;
  const bool swap = file_little != host_is_little_endian();
  cv::Mat out(static_cast<int>(height), static_cast<int>(width),
              channels == 3 ? CV_32FC3 : CV_32FC1);
  for (int64_t r = 0; r < height; ++r) {
    // Rows are stored bottom-up.
    const uint8_t* src = data + pos + static_cast<size_t>(height - 1 - r) * row_bytes;
    auto* dst = out.ptr<uint8_t>(static_cast<int>(r));
    std::memcpy(dst, src, row_bytes);
    if (swap) {
      for (size_t k = 0; k < row_bytes; k += 4) {
        std::swap(dst[k], dst[k + 3]);
        std::swap(dst[k + 1], dst[k + 2]);
      }
    }
  }
  return out;
}

cv::Mat read_pfm(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file_bytes(path);
  return parse_pfm(bytes.data(), bytes.size(), path);
}

void write_pfm(const std::string& path, const cv::Mat& image, bool big_endian) {
  if (image.type() != CV_32FC1 && image.type() != CV_32FC3) {
    throw Error(path + ": write_pfm needs a CV_32FC1 or CV_32FC3 image");
  }
  const cv::Mat rgb = image.isContinuous() ? image : image.clone();
  std::string bytes = (image.channels() == 3 ? "PF\n" : "Pf\n") + std::to_string(image.cols) + " " +
                      std::to_string(image.rows) + "\n" + (big_endian ? "1.0" : "-1.0") + "\n";
  const size_t row_bytes = static_cast<size_t>(image.cols) * image.channels() * sizeof(float);
  const bool swap = big_endian == host_is_little_endian();
  for (int r = image.rows - 1; r >= 0; --r) {
    const auto* src = rgb.ptr<char>(r);
    std::string row(src, row_bytes);
    if (swap) {
      for (size_t k = 0; k < row_bytes; k += 4) {
        std::swap(row[k], row[k + 3]);
        std::swap(row[k + 1], row[k + 2]);
      }
    }
    bytes += row;
  }
  write_file_atomically(path, bytes);
}

}  // namespace tristereo
