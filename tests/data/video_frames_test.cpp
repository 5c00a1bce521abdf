#include "data/video_frames.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "core/error.h"

namespace tristereo {
namespace {

namespace fs = std::filesystem;

// Frame k of camera c: smooth colour ramps that move with k (what a codec keeps well).
cv::Mat frame_pixels(int c, int k) {
  cv::Mat bgr(48, 64, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      bgr.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uint8_t>(2 * x + 20 * k), static_cast<uint8_t>(3 * y + 30 * c),
                    static_cast<uint8_t>(100 + 10 * k));
    }
  }
  return bgr;
}

std::string write_video(const fs::path& dir, int c, int frames) {
  const std::string path = (dir / ("cam" + std::to_string(c) + ".avi")).string();
  cv::VideoWriter out(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
  EXPECT_TRUE(out.isOpened());
  for (int k = 0; k < frames; ++k) out.write(frame_pixels(c, k));
  return path;
}

// The mean absolute difference (in [0, 1] units) between a view and the frame written.
double difference(const cv::Mat& view, int c, int k) {
  cv::Mat rgb, written;
  cv::cvtColor(frame_pixels(c, k), rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(written, CV_32F, 1.0 / 255.0);
  return cv::mean(cv::abs(view - written))[0];
}

TEST(VideoFrames, FrameKOfEachVideoIsSampleKToTheShortestVideo) {
  const fs::path dir = fs::temp_directory_path() / "tristereo_video_frames_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<std::string> videos = {write_video(dir, 0, 4), write_video(dir, 1, 4),
                                           write_video(dir, 2, 3)};
  std::vector<int64_t> counts;
  const auto data = make_video_dataset(videos, RigLayout::kInline, &counts);
  EXPECT_EQ(counts, (std::vector<int64_t>{4, 4, 3}));
  ASSERT_EQ(data->size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    const Sample s = data->get(k);
    EXPECT_EQ(s.id, "frame_00000" + std::to_string(k));
    ASSERT_EQ(s.left.type(), CV_32FC3);
    EXPECT_FALSE(s.binocular);
    // JPEG keeps these ramps within a level or two; the next frame is 10 levels away.
    EXPECT_LT(difference(s.left, 0, static_cast<int>(k)), 0.02);
    EXPECT_LT(difference(s.middle, 1, static_cast<int>(k)), 0.02);
    EXPECT_LT(difference(s.right, 2, static_cast<int>(k)), 0.02);
    EXPECT_GT(difference(s.left, 0, static_cast<int>(k) + 1), 0.03);
  }
  // Out of order: a seek, the same frame.
  const Sample again = data->get(1);
  EXPECT_LT(difference(again.left, 0, 1), 0.02);
  EXPECT_THROW(data->get(3), Error);

  // An L-shaped rig's second video is its Top view.
  const Sample l_shaped = make_video_dataset(videos, RigLayout::kLShaped)->get(0);
  EXPECT_TRUE(l_shaped.l_shaped());
  EXPECT_TRUE(l_shaped.middle.empty());
  EXPECT_LT(difference(l_shaped.top, 1, 0), 0.02);

  const auto pair = make_video_dataset({videos[0], videos[2]});
  const Sample p = pair->get(0);
  EXPECT_TRUE(p.binocular);
  EXPECT_LT(difference(p.right, 2, 0), 0.02);

  try {
    make_video_dataset({videos[0], (dir / "missing.avi").string(), videos[2]});
    ADD_FAILURE() << "a missing video opened";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.avi: no such video file"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(make_video_dataset({videos[0]}), Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tristereo
