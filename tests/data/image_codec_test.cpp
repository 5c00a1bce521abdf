#include "data/image_codec.h"

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

// OpenCV's imgcodecs is the independent truth: what we write it reads back, and what it writes
// we read the same as it does.
cv::Mat random_image(int type, uint64_t seed) {
  cv::Mat m(13, 17, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  return m;
}

double difference(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}

std::string error_of(const std::vector<uint8_t>& bytes) {
  return testing::thrown_message([&] { decode_image(bytes, "x.img"); });
}

TEST(ImageCodec, PngAndPnmAgreeWithOpenCvBothWays) {
  struct Case {
    const char* ext;
    int type;
  };
  const Case cases[] = {{".png", CV_8UC1},  {".png", CV_8UC3},  {".png", CV_8UC4},
                        {".png", CV_16UC1}, {".png", CV_16UC3}, {".png", CV_16UC4},
                        {".pgm", CV_8UC1},  {".pgm", CV_16UC1}, {".ppm", CV_8UC3},
                        {".ppm", CV_16UC3}};
  uint64_t seed = 1;
  for (const Case& c : cases) {
    const cv::Mat image = random_image(c.type, seed++);
    const std::vector<uint8_t> ours = encode_image(image, c.ext, "out");
    EXPECT_EQ(difference(cv::imdecode(ours, cv::IMREAD_UNCHANGED), image), 0) << c.ext << c.type;
    std::vector<uint8_t> theirs;
    ASSERT_TRUE(cv::imencode(c.ext, image, theirs));
    EXPECT_EQ(difference(decode_image(theirs, "in"), image), 0) << c.ext << c.type;
  }
}

TEST(ImageCodec, JpegDecodesAsOpenCvDoesAndEncodesCloseToTheImage) {
  cv::Mat smooth(40, 48, CV_8UC3);
  for (int y = 0; y < smooth.rows; ++y) {
    for (int x = 0; x < smooth.cols; ++x) {
      smooth.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uint8_t>(4 * x), static_cast<uint8_t>(5 * y),
                    static_cast<uint8_t>(2 * x + 2 * y));
    }
  }
  cv::Mat grey;
  cv::cvtColor(smooth, grey, cv::COLOR_BGR2GRAY);
  for (const cv::Mat& image : {smooth, grey}) {
    std::vector<uint8_t> theirs;
    ASSERT_TRUE(cv::imencode(".jpg", image, theirs));
    const cv::Mat decoded = decode_image(theirs, "in.jpg");
    EXPECT_LE(difference(decoded, cv::imdecode(theirs, cv::IMREAD_UNCHANGED)), 1);
    const cv::Mat back = cv::imdecode(encode_image(image, ".jpg", "out.jpg"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), image.type());
    EXPECT_LT(cv::norm(back, image, cv::NORM_L1) / static_cast<double>(image.total()), 3.0);
  }
  EXPECT_THROW(encode_image(cv::Mat(4, 4, CV_16UC1, cv::Scalar(1)), ".jpg", "deep.jpg"), Error);
}

// A PNG written through libpng itself: the kinds OpenCV does not write (palette, interlaced,
// 2-bit grey, grey with alpha).
std::vector<uint8_t> png_bytes(int width, int height, int bit_depth, int colour, int interlace,
                               const std::vector<uint8_t>& packed_rows,
                               const std::vector<png_color>& palette = {}) {
  std::vector<uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep d, size_t n) {
        auto* v = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p));
        v->insert(v->end(), d, d + n);
      },
      nullptr);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               bit_depth, colour, interlace, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (!palette.empty()) png_set_PLTE(png, info, palette.data(), static_cast<int>(palette.size()));
  png_write_info(png, info);
  const size_t stride = packed_rows.size() / static_cast<size_t>(height);
  const int passes = png_set_interlace_handling(png);
  for (int pass = 0; pass < passes; ++pass) {
    for (int y = 0; y < height; ++y) {
      png_write_row(png, packed_rows.data() + stride * static_cast<size_t>(y));
    }
  }
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

TEST(ImageCodec, PalettesInterlacingLowBitGreyAndGreyAlphaRead) {
  // A 4x2 palette image: indices 0..3 of red, green, blue, white.
  const std::vector<png_color> palette = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
  const std::vector<uint8_t> indices = {0, 1, 2, 3, 3, 2, 1, 0};
  const cv::Mat p = decode_image(
      png_bytes(4, 2, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE, indices, palette), "p.png");
  ASSERT_EQ(p.type(), CV_8UC3);
  EXPECT_EQ(p.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));  // red, in BGR
  EXPECT_EQ(p.at<cv::Vec3b>(0, 2), cv::Vec3b(255, 0, 0));
  EXPECT_EQ(p.at<cv::Vec3b>(1, 0), cv::Vec3b(255, 255, 255));

  // Interlaced 16-bit RGB reads as the same pixels as plain, and as OpenCV reads it.
  const cv::Mat image = random_image(CV_16UC3, 7);
  std::vector<uint8_t> rows;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      for (int c = 2; c >= 0; --c) {  // RGB, big-endian
        const uint16_t v = image.at<cv::Vec3w>(y, x)[c];
        rows.push_back(static_cast<uint8_t>(v >> 8));
        rows.push_back(static_cast<uint8_t>(v & 0xFF));
      }
    }
  }
  const std::vector<uint8_t> interlaced =
      png_bytes(image.cols, image.rows, 16, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7, rows);
  EXPECT_EQ(difference(decode_image(interlaced, "i.png"), image), 0);
  EXPECT_EQ(
      difference(decode_image(interlaced, "i.png"), cv::imdecode(interlaced, cv::IMREAD_UNCHANGED)),
      0);

  // 2-bit grey widens to 8 bit as OpenCV widens it: 0, 85, 170, 255.
  const std::vector<uint8_t> two_bit = {0b00011011};  // 0 1 2 3
  const std::vector<uint8_t> g2 =
      png_bytes(4, 1, 2, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, two_bit);
  const cv::Mat g = decode_image(g2, "g2.png");
  ASSERT_EQ(g.type(), CV_8UC1);
  EXPECT_EQ(g.at<uint8_t>(0, 1), 85);
  EXPECT_EQ(g.at<uint8_t>(0, 3), 255);
  EXPECT_EQ(difference(g, cv::imdecode(g2, cv::IMREAD_UNCHANGED)), 0);

  // Grey with alpha: the grey, alpha dropped.
  const std::vector<uint8_t> ga = {10, 200, 20, 0};
  const cv::Mat a =
      decode_image(png_bytes(2, 1, 8, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_INTERLACE_NONE, ga), "ga.png");
  ASSERT_EQ(a.type(), CV_8UC1);
  EXPECT_EQ(a.at<uint8_t>(0, 1), 20);
}

// Whatever a file holds, decoding gives an image or an Error naming it: truncated at every
// length, bytes overwritten, headers that promise more than the file or kMaxImagePixels.
TEST(ImageCodec, DamagedAndHostileFilesAreErrorsNamingTheFile) {
  const cv::Mat image = random_image(CV_8UC3, 3);
  for (const char* ext : {".png", ".jpg", ".ppm"}) {
    const std::vector<uint8_t> whole = encode_image(image, ext, "w");
    for (size_t n = 1; n < whole.size(); n += 7) {
      const std::vector<uint8_t> cut(whole.begin(), whole.begin() + static_cast<long>(n));
      const std::string e = error_of(cut);
      // A JPEG cut short decodes with grey rows (read_image_as_stored rejects it beforehand); a
      // PNG needs no more than its image data.
      const bool may_read =
          std::string(ext) == ".jpg" || (std::string(ext) == ".png" && n + 12 >= whole.size());
      if (!may_read || !e.empty()) {
        EXPECT_EQ(e.rfind("x.img: ", 0), 0u) << ext << n << e;
      }
    }
    std::mt19937 rng(5);
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<uint8_t> damaged = whole;
      for (int k = 0; k < 4; ++k) damaged[8 + rng() % (damaged.size() - 8)] = uint8_t(rng());
      const std::string e = error_of(damaged);
      EXPECT_TRUE(e.empty() || e.rfind("x.img: ", 0) == 0) << e;
    }
  }
  // A small PNG whose header (its CRC made right) says 12000x12000: refused before allocating.
  std::vector<uint8_t> bomb = encode_image(image, ".png", "w");
  for (int i = 0; i < 4; ++i) {
    bomb[16 + i] = bomb[20 + i] = static_cast<uint8_t>(12000u >> (24 - 8 * i));  // big-endian
  }
  const uLong crc = crc32(0, bomb.data() + 12, 17);  // the chunk's type and data
  for (int i = 0; i < 4; ++i) bomb[29 + i] = static_cast<uint8_t>(crc >> (24 - 8 * i));
  const std::string claimed = error_of(bomb);
  EXPECT_NE(claimed.find("says 12000x12000 pixels, more than its"), std::string::npos) << claimed;
  const std::string huge = "P5\n100000 100000\n255\n";
  EXPECT_NE(error_of({huge.begin(), huge.end()}).find("more than the"), std::string::npos);
  const std::string short_pnm = "P6\n4 4\n255\nabc";
  EXPECT_NE(error_of({short_pnm.begin(), short_pnm.end()}).find("ends early"), std::string::npos);
  const std::string text = "P2\n2 2\n255\n1 2 3 4\n";
  EXPECT_NE(error_of({text.begin(), text.end()}).find("binary ones"), std::string::npos);
  const std::string other = "GIF89a......";
  EXPECT_NE(error_of({other.begin(), other.end()}).find("not an image format"), std::string::npos);
}

TEST(ImageCodec, WhatAFormatCannotHoldIsAnErrorNamingIt) {
  const cv::Mat colour = random_image(CV_8UC3, 9), grey = random_image(CV_8UC1, 9);
  EXPECT_THROW(encode_image(colour, ".pgm", "c.pgm"), Error);
  EXPECT_THROW(encode_image(grey, ".ppm", "g.ppm"), Error);
  EXPECT_THROW(encode_image(cv::Mat(2, 2, CV_32FC1), ".png", "f.png"), Error);
  try {
    encode_image(grey, ".bmp", "g.bmp");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("g.bmp: cannot write the format '.bmp'"),
              std::string::npos)
        << e.what();
  }
  // A view of a larger matrix (not continuous) is written as its own pixels.
  const cv::Mat big = random_image(CV_16UC1, 4);
  const cv::Mat part = big(cv::Rect(2, 3, 9, 5));
  EXPECT_EQ(difference(decode_image(encode_image(part, ".png", "p.png"), "p.png"), part), 0);
  EXPECT_EQ(difference(decode_image(encode_image(part, ".pgm", "p.pgm"), "p.pgm"), part), 0);
}

}  // namespace
}  // namespace tristereo
