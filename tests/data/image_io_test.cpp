#include "data/image_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::string error_of(const std::string& path, PixelScaling s = PixelScaling::kFullRange) {
  return testing::thrown_message([&] { read_image(path, s); });
}

TEST(ImageIo, ReadsEightAndSixteenBitGreyAndColourAsRgb) {
  testing::TempDir dir;
  cv::Mat bgr(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));  // B G R
  cv::imwrite(dir.file("c.png"), bgr);
  cv::Mat c = read_image(dir.file("c.png"));
  ASSERT_EQ(c.type(), CV_32FC3);
  EXPECT_FLOAT_EQ(c.at<cv::Vec3f>(0, 0)[0], 30 / 255.f);  // R first
  EXPECT_FLOAT_EQ(c.at<cv::Vec3f>(0, 0)[2], 10 / 255.f);

  cv::Mat grey16(4, 6, CV_16UC1, cv::Scalar(65535));
  grey16.at<uint16_t>(1, 1) = 0;
  for (const char* name : {"g16.png", "g16.pgm"}) {
    cv::imwrite(dir.file(name), grey16);
    cv::Mat g = read_image(dir.file(name));
    EXPECT_FLOAT_EQ(g.at<cv::Vec3f>(0, 0)[1], 1.f) << name;
    EXPECT_FLOAT_EQ(g.at<cv::Vec3f>(1, 1)[2], 0.f) << name;
  }
  cv::Mat rgba(4, 6, CV_8UC4, cv::Scalar(0, 0, 255, 7));
  cv::imwrite(dir.file("a.png"), rgba);
  EXPECT_FLOAT_EQ(read_image(dir.file("a.png")).at<cv::Vec3f>(2, 2)[0], 1.f);
  cv::imwrite(dir.file("j.jpg"), bgr);
  EXPECT_NEAR(read_image(dir.file("j.jpg")).at<cv::Vec3f>(2, 2)[0], 30 / 255.f, 3 / 255.f);
  cv::Mat ppm16(3, 3, CV_16UC3, cv::Scalar(0, 32768, 65535));
  cv::imwrite(dir.file("p.ppm"), ppm16);
  EXPECT_NEAR(read_image(dir.file("p.ppm")).at<cv::Vec3f>(0, 0)[1], 0.5, 1e-4);
}

TEST(ImageIo, AsStoredKeepsDepthAndChannelsAndChecksTheSameWay) {
  testing::TempDir dir;
  cv::Mat sixteen(4, 6, CV_16UC1, cv::Scalar(40000));
  cv::imwrite(dir.file("g16.png"), sixteen);
  const cv::Mat back = read_image_as_stored(dir.file("g16.png"));
  EXPECT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, sixteen, cv::NORM_INF), 0);
  EXPECT_THROW(read_image_as_stored(dir.file("missing.png")), Error);
}

TEST(ImageIo, TenBitEisatsFramesAreMinMaxStretched) {
  testing::TempDir dir;
  cv::Mat raw(4, 4, CV_16UC1);
  for (int i = 0; i < 16; ++i) raw.at<uint16_t>(i / 4, i % 4) = static_cast<uint16_t>(100 + i * 50);
  cv::imwrite(dir.file("f_c0.pgm"), raw);  // values 100..850 of 1023
  const cv::Mat img = read_image(dir.file("f_c0.pgm"), PixelScaling::kMinMax);
  EXPECT_FLOAT_EQ(img.at<cv::Vec3f>(0, 0)[0], 0.f);
  EXPECT_FLOAT_EQ(img.at<cv::Vec3f>(3, 3)[0], 1.f);
  // Quantised to 8 bit as the official loaders do: (v - min) / (max - min) * 255, rounded.
  EXPECT_FLOAT_EQ(img.at<cv::Vec3f>(0, 1)[2], std::round(50.0 / 750 * 255) / 255.f);
}

TEST(ImageIo, BadFilesAreClearErrors) {
  testing::TempDir dir;
  EXPECT_NE(error_of(dir.file("none.png")).find("no such image"), std::string::npos);
  std::ofstream(dir.file("text.png")) << "hello";
  EXPECT_NE(error_of(dir.file("text.png")).find("cannot decode"), std::string::npos);
  // A real PNG cut short.
  cv::Mat noise(64, 64, CV_8UC3);
  cv::randu(noise, 0, 255);
  cv::imwrite(dir.file("full.png"), noise);
  std::filesystem::copy_file(dir.file("full.png"), dir.file("cut.png"));
  std::filesystem::resize_file(dir.file("cut.png"),
                               std::filesystem::file_size(dir.file("full.png")) / 2);
  const std::string cut = error_of(dir.file("cut.png"));
  EXPECT_NE(cut.find("cut.png"), std::string::npos) << cut;
  EXPECT_NE(cut.find("cannot decode"), std::string::npos) << cut;
  // Whatever is not an image file says what it is.
  EXPECT_NE(error_of(dir.path().string()).find("a folder, not an image"), std::string::npos);
  EXPECT_NE(error_of("/dev/null").find("/dev/null: a character device, not an image file"),
            std::string::npos);
  std::ofstream(dir.file("empty.png")).flush();
  EXPECT_NE(error_of(dir.file("empty.png")).find("an empty file"), std::string::npos);
  // A JPEG cut short decodes with grey rows and a warning: an error here. Whole, it reads.
  cv::imwrite(dir.file("full.jpg"), noise);
  EXPECT_EQ(error_of(dir.file("full.jpg")), "");
  std::filesystem::copy_file(dir.file("full.jpg"), dir.file("cut.jpg"));
  std::filesystem::resize_file(dir.file("cut.jpg"),
                               std::filesystem::file_size(dir.file("full.jpg")) * 2 / 3);
  const std::string jpeg = error_of(dir.file("cut.jpg"));
  EXPECT_NE(jpeg.find("cut.jpg: a JPEG cut short"), std::string::npos) << jpeg;
  cv::Mat a(2, 2, CV_8UC3), b(3, 2, CV_8UC3);
  try {
    check_same_size(a, "L.png", b, "R.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("R.png is 2x3"), std::string::npos) << e.what();
  }
}

TEST(ImageIo, WritesEightBitPngRoundTrip) {
  testing::TempDir dir;
  cv::Mat img(5, 5, CV_32FC3, cv::Scalar(0.2f, 0.4f, 0.6f));
  write_png(dir.file("o.png"), img);
  const cv::Mat back = read_image(dir.file("o.png"));
  EXPECT_NEAR(cv::norm(back, img, cv::NORM_INF), 0, 0.5 / 255 + 1e-6);
}

// Pixels as stored go back out as they came in (16-bit, 4 channels), through a temporary name.
TEST(ImageIo, WritesImagesAsStoredWholeInTheFormatTheExtensionNames) {
  testing::TempDir dir;
  cv::Mat deep(5, 7, CV_16UC4);
  cv::randu(deep, 0, 65536);
  write_image_as_stored(dir.file("deep.png"), deep);
  EXPECT_EQ(cv::norm(read_image_as_stored(dir.file("deep.png")), deep, cv::NORM_INF), 0);
  cv::Mat grey(5, 7, CV_8UC1, cv::Scalar(9));
  write_image_as_stored(dir.file("grey.pgm"), grey);
  EXPECT_EQ(cv::norm(read_image_as_stored(dir.file("grey.pgm")), grey, cv::NORM_INF), 0);
  EXPECT_THROW(write_image_as_stored(dir.file("no_extension"), grey), Error);
  EXPECT_THROW(write_image_as_stored(dir.file("x.unknown"), grey), Error);
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += !e.is_directory();
  EXPECT_EQ(files, 2u);  // no temporary left behind
}

}  // namespace
}  // namespace tristereo
