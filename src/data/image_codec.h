#pragma once

// The image formats tristereo reads and writes — PNG (libpng), JPEG (libjpeg) and binary PGM/PPM —
// between bytes and OpenCV matrices, in OpenCV's channel order (grey, BGR, BGRA). Not OpenCV's
// imgcodecs: Debian builds it against GDAL, and loading it and its 140 libraries cost a process
// more than the classical matchers' work on a 640x480 triple (docs/speed.md, "Start-up").

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tristereo {

// The pixels as stored: CV_8U or CV_16U with 1 channel (grey; a grey PNG's alpha dropped), 3 (BGR)
// or 4 (BGRA: a colour PNG's alpha or transparent colour); a palette is expanded, grey below 8
// bit widened to 8, no gamma applied. Throws Error, its message starting with `name`: not one of
// the formats, truncated or corrupt, larger than kMaxImagePixels
// or than its bytes can hold.
cv::Mat decode_image(const std::vector<uint8_t>& bytes, const std::string& name);

// `image` (CV_8U or CV_16U; grey, BGR or BGRA) encoded in the format `extension` names
// (".png", ".jpg"/".jpeg": 8-bit grey or BGR, quality 95; ".pgm": grey, ".ppm": BGR, ".pnm":
// either). Throws Error, its message starting with `name`, for another extension or a matrix the
// format cannot hold.
std::vector<uint8_t> encode_image(const cv::Mat& image, const std::string& extension,
                                  const std::string& name);

// Whether a file's name ends in the extension of a format decode_image reads (.png, .jpg,
// .jpeg, .pgm, .ppm, .pnm; any case).
bool is_image_file_name(const std::string& name);
inline constexpr const char* kImageExtensions = ".png, .jpg, .jpeg, .pgm, .ppm, .pnm";

// A decoded image's largest size: a crafted header cannot make the reader allocate more.
constexpr int64_t kMaxImagePixels = int64_t{1} << 28;

}  // namespace tristereo
