#include "data/image_codec.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

// After png.h, which wants to be first to see setjmp.h.
#include <jpeglib.h>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace tristereo {

namespace {

constexpr int64_t kMaxCompression = 2048;  // decoded bytes per file byte (check_size)

// libpng and libjpeg report errors by longjmp; the functions that call setjmp below hold only
// trivially destructible locals (skipping a destructor would be undefined), and what outlives
// an error lives in their callers.
struct ImageShape {
  int rows = 0, cols = 0, channels = 0, depth = CV_8U;
};

// A header may promise any size; what a file of `file_bytes` can hold is bounded (deflate packs at
// most 1032:1; a JPEG of real content far less), so that a few bytes cannot make the reader
// allocate gigabytes.
void check_size(const ImageShape& s, const std::string& name, size_t file_bytes) {
  if (s.rows <= 0 || s.cols <= 0) throw Error(name + ": an image of no pixels");
  const int64_t pixels = int64_t{s.rows} * s.cols;
  const std::string size = std::to_string(s.cols) + "x" + std::to_string(s.rows);
  if (pixels > kMaxImagePixels) {
    throw Error(name + ": " + size + " pixels, more than the " + std::to_string(kMaxImagePixels) +
                " tristereo reads");
  }
  const int64_t raw = pixels * s.channels * (s.depth == CV_16U ? 2 : 1);
  if (raw > kMaxCompression * static_cast<int64_t>(file_bytes) + (int64_t{1} << 20)) {
    throw Error(name + ": its header says " + size + " pixels, more than its " +
                std::to_string(file_bytes) + " bytes can hold (truncated or crafted)");
  }
}

std::vector<uint8_t*> row_pointers(cv::Mat& m) {
  std::vector<uint8_t*> rows(static_cast<size_t>(m.rows));
  for (int r = 0; r < m.rows; ++r) rows[static_cast<size_t>(r)] = m.ptr<uint8_t>(r);
  return rows;
}

// ---- PNG ----

struct PngIo {
  char message[256] = "";
  const uint8_t* data = nullptr;  // reading: the file, its size and the next byte
  size_t size = 0, at = 0;
  std::vector<uint8_t>* out = nullptr;  // writing
};

PngIo& png_io(png_structp png) { return *static_cast<PngIo*>(png_get_error_ptr(png)); }

void png_fail(png_structp png, png_const_charp message) {
  std::snprintf(png_io(png).message, sizeof png_io(png).message, "%s", message);
  png_longjmp(png, 1);
}
void png_quiet(png_structp, png_const_charp) {}

void png_read_bytes(png_structp png, png_bytep to, size_t n) {
  PngIo& io = png_io(png);
  if (n > io.size - io.at) png_error(png, "the file ends early (truncated)");
  std::memcpy(to, io.data + io.at, n);
  io.at += n;
}

void png_write_bytes(png_structp png, png_bytep from, size_t n) {
  try {
    png_io(png).out->insert(png_io(png).out->end(), from, from + n);
  } catch (const std::bad_alloc&) {
    png_error(png, "out of memory");
  }
}
void png_flush_nothing(png_structp) {}

struct PngRead {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngRead() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

// The header, with the transforms to grey / BGR / BGRA at 8 or 16 bit (little-endian) set.
bool png_read_shape(png_structp png, png_infop info, ImageShape* shape) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, nullptr, png_read_bytes);
  png_set_user_limits(png, 1u << 20, 1u << 20);
  png_read_info(png, info);
  const int colour = png_get_color_type(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour & PNG_COLOR_MASK_COLOR) {
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    png_set_bgr(png);
  } else {
    png_set_expand_gray_1_2_4_to_8(png);
    png_set_strip_alpha(png);
  }
  if (png_get_bit_depth(png, info) == 16) png_set_swap(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  shape->rows = static_cast<int>(png_get_image_height(png, info));
  shape->cols = static_cast<int>(png_get_image_width(png, info));
  shape->channels = png_get_channels(png, info);
  shape->depth = png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U;
  return true;
}

bool png_read_rows(png_structp png, uint8_t** rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  return true;
}

cv::Mat decode_png(const std::vector<uint8_t>& bytes, const std::string& name) {
  PngIo io;
  io.data = bytes.data();
  io.size = bytes.size();
  PngRead r;
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &io, png_fail, png_quiet);
  if (r.png) r.info = png_create_info_struct(r.png);
  if (!r.info) throw Error(name + ": out of memory for the PNG reader");
  ImageShape s;
  if (!png_read_shape(r.png, r.info, &s))
    throw Error(name + ": cannot decode the PNG (" + io.message + ")");
  check_size(s, name, bytes.size());
  if (s.channels != 1 && s.channels != 3 && s.channels != 4) {
    throw Error(name + ": a PNG of " + std::to_string(s.channels) + " channels");
  }
  cv::Mat image(s.rows, s.cols, CV_MAKETYPE(s.depth, s.channels));
  std::vector<uint8_t*> rows = row_pointers(image);
  if (!png_read_rows(r.png, rows.data())) {
    throw Error(name + ": cannot decode the PNG (truncated or corrupt: " + io.message + ")");
  }
  return image;
}

struct PngWrite {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngWrite() { png_destroy_write_struct(&png, info ? &info : nullptr); }
};

bool png_write(png_structp png, png_infop info, const ImageShape* s, uint8_t** rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, nullptr, png_write_bytes, png_flush_nothing);
  // One filter for every row (SUB: the difference to the left neighbour) and zlib's fastest
  // level on runs: on Art's view and its disparity map in 16 bit, half the time of libpng's
  // adaptive filters at level 1, for files 2 % larger.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, 1);
  png_set_compression_strategy(png, Z_RLE);
  const int colour = s->channels == 1   ? PNG_COLOR_TYPE_GRAY
                     : s->channels == 3 ? PNG_COLOR_TYPE_RGB
                                        : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(s->cols), static_cast<png_uint_32>(s->rows),
               s->depth == CV_16U ? 16 : 8, colour, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (s->channels > 1) png_set_bgr(png);
  if (s->depth == CV_16U) png_set_swap(png);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

std::vector<uint8_t> encode_png(const cv::Mat& image, const std::string& name) {
  std::vector<uint8_t> out;
  PngIo io;
  io.out = &out;
  PngWrite w;
  w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &io, png_fail, png_quiet);
  if (w.png) w.info = png_create_info_struct(w.png);
  if (!w.info) throw Error(name + ": out of memory for the PNG writer");
  cv::Mat m = image.isContinuous() ? image : image.clone();
  std::vector<uint8_t*> rows = row_pointers(m);
  const ImageShape s{m.rows, m.cols, m.channels(), m.depth()};
  if (!png_write(w.png, w.info, &s, rows.data())) {
    throw Error(name + ": PNG encoding failed (" + io.message + ")");
  }
  return out;
}

// ---- JPEG ----

struct JpegErrors {
  jpeg_error_mgr manager;  // first: libjpeg passes a pointer to it
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = "";
};

void jpeg_fail(j_common_ptr info) {
  auto* errors = reinterpret_cast<JpegErrors*>(info->err);
  info->err->format_message(info, errors->message);
  std::longjmp(errors->jump, 1);
}
void jpeg_quiet(j_common_ptr, int) {}  // warnings (a cut-short file is caught before)

struct JpegRead {
  jpeg_decompress_struct info{};
  JpegErrors errors;
  bool created = false;
  ~JpegRead() {
    if (created) jpeg_destroy_decompress(&info);
  }
};

bool jpeg_read_shape(JpegRead* r, const std::vector<uint8_t>* bytes, ImageShape* s) {
  if (setjmp(r->errors.jump)) return false;
  jpeg_create_decompress(&r->info);
  r->created = true;
  jpeg_mem_src(&r->info, bytes->data(), static_cast<unsigned long>(bytes->size()));
  jpeg_read_header(&r->info, TRUE);
  if (r->info.jpeg_color_space == JCS_CMYK || r->info.jpeg_color_space == JCS_YCCK) {
    std::snprintf(r->errors.message, sizeof r->errors.message, "CMYK, not grey or colour");
    return false;
  }
  const bool grey = r->info.num_components == 1;
  r->info.out_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&r->info);
  *s = {static_cast<int>(r->info.output_height), static_cast<int>(r->info.output_width),
        r->info.output_components, CV_8U};
  return true;
}

bool jpeg_read_rows(JpegRead* r, uint8_t** rows) {
  if (setjmp(r->errors.jump)) return false;
  while (r->info.output_scanline < r->info.output_height) {
    jpeg_read_scanlines(&r->info, rows + r->info.output_scanline,
                        r->info.output_height - r->info.output_scanline);
  }
  jpeg_finish_decompress(&r->info);
  return true;
}

cv::Mat decode_jpeg(const std::vector<uint8_t>& bytes, const std::string& name) {
  JpegRead r;
  r.info.err = jpeg_std_error(&r.errors.manager);
  r.errors.manager.error_exit = jpeg_fail;
  r.errors.manager.emit_message = jpeg_quiet;
  ImageShape s;
  if (!jpeg_read_shape(&r, &bytes, &s)) {
    throw Error(name + ": cannot decode the JPEG (" + r.errors.message + ")");
  }
  check_size(s, name, bytes.size());
  cv::Mat image(s.rows, s.cols, CV_MAKETYPE(CV_8U, s.channels));
  std::vector<uint8_t*> rows = row_pointers(image);
  if (!jpeg_read_rows(&r, rows.data())) {
    throw Error(name + ": cannot decode the JPEG (" + r.errors.message + ")");
  }
  return image;
}

struct JpegWrite {
  jpeg_compress_struct info{};
  JpegErrors errors;
  unsigned char* buffer = nullptr;  // jpeg_mem_dest's, malloc'd
  unsigned long size = 0;
  bool created = false;
  ~JpegWrite() {
    if (created) jpeg_destroy_compress(&info);
    std::free(buffer);
  }
};

bool jpeg_write(JpegWrite* w, const ImageShape* s, uint8_t** rows) {
  if (setjmp(w->errors.jump)) return false;
  jpeg_create_compress(&w->info);
  w->created = true;
  jpeg_mem_dest(&w->info, &w->buffer, &w->size);
  w->info.image_width = static_cast<JDIMENSION>(s->cols);
  w->info.image_height = static_cast<JDIMENSION>(s->rows);
  w->info.input_components = s->channels;
  w->info.in_color_space = s->channels == 1 ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_set_defaults(&w->info);
  jpeg_set_quality(&w->info, 95, TRUE);
  jpeg_start_compress(&w->info, TRUE);
  jpeg_write_scanlines(&w->info, rows, static_cast<JDIMENSION>(s->rows));
  jpeg_finish_compress(&w->info);
  return true;
}

std::vector<uint8_t> encode_jpeg(const cv::Mat& image, const std::string& name) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw Error(name + ": JPEG holds 8-bit grey or colour only");
  }
  JpegWrite w;
  w.info.err = jpeg_std_error(&w.errors.manager);
  w.errors.manager.error_exit = jpeg_fail;
  w.errors.manager.emit_message = jpeg_quiet;
  cv::Mat m = image.isContinuous() ? image : image.clone();
  std::vector<uint8_t*> rows = row_pointers(m);
  const ImageShape s{m.rows, m.cols, m.channels(), CV_8U};
  if (!jpeg_write(&w, &s, rows.data())) {
    throw Error(name + ": JPEG encoding failed (" + w.errors.message + ")");
  }
  return {w.buffer, w.buffer + w.size};
}

// ---- PGM / PPM (binary: P5, P6) ----

// The header's next number, after white space and comments; -1 where there is none.
int64_t pnm_number(const std::vector<uint8_t>& b, size_t& at) {
  while (at < b.size()) {
    if (b[at] == '#') {
      while (at < b.size() && b[at] != '\n') ++at;
    } else if (std::isspace(b[at])) {
      ++at;
    } else {
      break;
    }
  }
  int64_t v = -1;
  while (at < b.size() && std::isdigit(b[at]) && v < (int64_t{1} << 40)) {
    v = (v < 0 ? 0 : v * 10) + (b[at++] - '0');
  }
  return v;
}

cv::Mat decode_pnm(const std::vector<uint8_t>& bytes, const std::string& name) {
  if (bytes[1] != '5' && bytes[1] != '6') {
    throw Error(name + ": a text PGM/PPM (P" + std::string(1, static_cast<char>(bytes[1])) +
                "); tristereo reads the binary ones (P5, P6)");
  }
  size_t at = 2;
  const int64_t cols = pnm_number(bytes, at), rows = pnm_number(bytes, at);
  const int64_t maxval = pnm_number(bytes, at);
  if (cols <= 0 || rows <= 0 || maxval <= 0 || maxval > 65535 || at >= bytes.size() ||
      !std::isspace(bytes[at])) {
    throw Error(
        name +
        ": cannot decode the PGM/PPM header (expected width, height and a maximum of 1-65535)");
  }
  ++at;
  ImageShape s{static_cast<int>(std::min<int64_t>(rows, 1 << 30)),
               static_cast<int>(std::min<int64_t>(cols, 1 << 30)), bytes[1] == '5' ? 1 : 3,
               maxval > 255 ? CV_16U : CV_8U};
  check_size(s, name, bytes.size());
  const size_t sample = s.depth == CV_16U ? 2 : 1;
  const size_t row_bytes = static_cast<size_t>(s.cols) * static_cast<size_t>(s.channels) * sample;
  if (bytes.size() - at < row_bytes * static_cast<size_t>(s.rows)) {
    throw Error(name + ": cannot decode the PGM/PPM (the file ends early: truncated)");
  }
  cv::Mat image(s.rows, s.cols, CV_MAKETYPE(s.depth, s.channels));
  for (int r = 0; r < s.rows; ++r) {
    const uint8_t* from = bytes.data() + at + row_bytes * static_cast<size_t>(r);
    if (sample == 1) {
      std::memcpy(image.ptr<uint8_t>(r), from, row_bytes);
    } else {
      uint16_t* to = image.ptr<uint16_t>(r);
      for (size_t i = 0; i < row_bytes / 2; ++i) {
        to[i] = static_cast<uint16_t>(from[2 * i] << 8 | from[2 * i + 1]);  // big-endian
      }
    }
  }
  if (s.channels == 3) cv::cvtColor(image, image, cv::COLOR_RGB2BGR);
  return image;
}

std::vector<uint8_t> encode_pnm(const cv::Mat& image, const std::string& name) {
  if (image.channels() != 1 && image.channels() != 3) {
    throw Error(name + ": PGM/PPM holds grey or colour, not " + std::to_string(image.channels()) +
                " channels");
  }
  cv::Mat m;
  if (image.channels() == 3) {
    cv::cvtColor(image, m, cv::COLOR_BGR2RGB);
  } else {
    m = image;
  }
  const bool wide = m.depth() == CV_16U;
  const std::string header = std::string(m.channels() == 1 ? "P5\n" : "P6\n") +
                             std::to_string(m.cols) + " " + std::to_string(m.rows) + "\n" +
                             (wide ? "65535\n" : "255\n");
  std::vector<uint8_t> out(header.begin(), header.end());
  const size_t row_values = static_cast<size_t>(m.cols) * static_cast<size_t>(m.channels());
  out.reserve(out.size() + row_values * (wide ? 2 : 1) * static_cast<size_t>(m.rows));
  for (int r = 0; r < m.rows; ++r) {
    if (!wide) {
      const uint8_t* from = m.ptr<uint8_t>(r);
      out.insert(out.end(), from, from + row_values);
      continue;
    }
    const uint16_t* from = m.ptr<uint16_t>(r);
    for (size_t i = 0; i < row_values; ++i) {
      out.push_back(static_cast<uint8_t>(from[i] >> 8));
      out.push_back(static_cast<uint8_t>(from[i] & 0xFF));
    }
  }
  return out;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

cv::Mat decode_image(const std::vector<uint8_t>& bytes, const std::string& name) {
  static const uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0) {
    return decode_png(bytes, name);
  }
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
    return decode_jpeg(bytes, name);
  }
  if (bytes.size() >= 3 && bytes[0] == 'P' && bytes[1] >= '1' && bytes[1] <= '6') {
    return decode_pnm(bytes, name);
  }
  throw Error(name +
              ": cannot decode: not an image format tristereo reads (PNG, JPEG, binary PGM/PPM)");
}

bool is_image_file_name(const std::string& name) {
  const size_t dot = name.rfind('.');
  if (dot == std::string::npos) return false;
  const std::string ext = lower(name.substr(dot));
  for (const char* known : {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".pnm"}) {
    if (ext == known) return true;
  }
  return false;
}

std::vector<uint8_t> encode_image(const cv::Mat& image, const std::string& extension,
                                  const std::string& name) {
  if (image.empty()) throw Error(name + ": no pixels to write");
  if (image.depth() != CV_8U && image.depth() != CV_16U) {
    throw Error(name + ": images are written with 8- or 16-bit pixels");
  }
  const int channels = image.channels();
  if (channels != 1 && channels != 3 && channels != 4) {
    throw Error(name + ": " + std::to_string(channels) + " channels; grey, BGR or BGRA expected");
  }
  const std::string ext = lower(extension);
  if (ext == ".png") return encode_png(image, name);
  if (ext == ".jpg" || ext == ".jpeg") return encode_jpeg(image, name);
  if ((ext == ".pgm" && channels == 1) || (ext == ".ppm" && channels == 3) || ext == ".pnm") {
    return encode_pnm(image, name);
  }
  if (ext == ".pgm" || ext == ".ppm") {
    throw Error(name + ": " + ext + " holds " + (ext == ".pgm" ? "grey" : "colour") +
                " pixels, not " + std::to_string(channels) + " channels");
  }
  throw Error(name + ": cannot write the format '" + extension +
              "' (tristereo writes .png, .jpg, .pgm, .ppm)");
}

}  // namespace tristereo
