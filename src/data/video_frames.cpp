#include "data/video_frames.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_target.h"
#include "data/image_io.h"

namespace tristereo {

namespace {

class VideoFrames : public Dataset {
 public:
  VideoFrames(const std::vector<std::string>& paths, RigLayout layout, std::vector<int64_t>* counts)
      : paths_(paths), layout_(layout), videos_(paths.size()) {
    if (paths.size() != 2 && paths.size() != 3) {
      throw Error(fmt::format(
          "--video: give 3 videos (Left, Middle or Top, Right) or 2 (a stereo pair), not {}",
          paths.size()));
    }
    std::vector<int64_t> frames;
    for (size_t v = 0; v < paths.size(); ++v) {
      // Checked first: OpenCV's backends would each print their own failure for a missing file.
      require_regular_file(paths[v], "video file");
      note_input(paths[v]);
      if (!videos_[v].open(paths[v])) {
        throw Error(paths[v] +
                    ": cannot be opened as a video (missing, or a format OpenCV's "
                    "videoio cannot decode)");
      }
      frames.push_back(static_cast<int64_t>(videos_[v].get(cv::CAP_PROP_FRAME_COUNT)));
      if (frames.back() <= 0) throw Error(paths[v] + ": a video without frames");
    }
    size_ = static_cast<size_t>(*std::min_element(frames.begin(), frames.end()));
    if (counts) *counts = frames;
  }

  size_t size() const override { return size_; }
  std::string kind() const override { return "video"; }

  Sample get(size_t index) const override {
    if (index >= size_) throw Error(fmt::format("video frame {} of {}", index, size_));
    std::vector<cv::Mat> views;
    for (size_t v = 0; v < paths_.size(); ++v) views.push_back(frame(v, index));
    next_ = index + 1;
    return positional_sample(fmt::format("frame_{:06d}", index), views, paths_, layout_);
  }

 private:
  // Frame `index` of video v: the next one decoded, or after a seek where the stream jumps.
  cv::Mat frame(size_t v, size_t index) const {
    if (index != next_) videos_[v].set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(index));
    cv::Mat pixels;
    if (!videos_[v].read(pixels) || pixels.empty()) {
      throw Error(fmt::format("{}: frame {} cannot be decoded", paths_[v], index));
    }
    return view_from_pixels(pixels);
  }

  std::vector<std::string> paths_;
  RigLayout layout_;
  mutable std::vector<cv::VideoCapture> videos_;  // reading advances them
  mutable size_t next_ = 0;
  size_t size_ = 0;
};

}  // namespace

std::unique_ptr<Dataset> make_video_dataset(const std::vector<std::string>& videos,
                                            RigLayout layout, std::vector<int64_t>* frame_counts) {
  return std::make_unique<VideoFrames>(videos, layout, frame_counts);
}

}  // namespace tristereo
