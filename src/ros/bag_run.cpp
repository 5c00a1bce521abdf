#include "ros/bag_run.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <deque>
#include <mutex>

#include "core/error.h"
#include "ros/bag_frames.h"
#include "ros/ros_messages.h"
#include "run/stream_run.h"

namespace tristereo::ros_bridge {

namespace {

// The rectification of a bag's raw views (every topic image_raw) by their camera_info, where
// neither a calibration nor a rig file says how (with a rig file the views are rectified).
std::unique_ptr<Rectifier> camera_info_rectification(const BagRunOptions& o,
                                                     const BagFrames& frames,
                                                     const Rectifier* calibration) {
  const auto raw = std::count_if(o.topics.begin(), o.topics.end(), is_raw_image_topic);
  if (raw == 0 || calibration || o.views_rectified) return nullptr;
  if (raw != static_cast<long>(o.topics.size())) {
    throw Error(o.bag +
                ": --topics mixes raw (image_raw) and rectified views: give the same kind "
                "for every camera");
  }
  if (!frames.rig()) {
    throw Error(o.bag + ": the raw views of " + o.topics.front() +
                " need their cameras' camera_info (D, K, R, P) beside them to be rectified, or "
                "--calib");
  }
  if (!frames.camera_info_has_intrinsics()) {  // K all zero: ROS's "uncalibrated"
    spdlog::warn(
        "{}: the camera_info beside {} gives no raw intrinsics (K is 0): its views are "
        "taken as rectified, the rig from its projections P",
        o.bag, o.topics.front());
    return nullptr;
  }
  spdlog::info("{}: raw views, rectified by their camera_info (D, K, R, P)", o.bag);
  return frames.camera_info_rectifier();
}

void warn_unmatched(const BagRunOptions& o, const BagFrames& frames) {
  const std::vector<int64_t>& unmatched = frames.unmatched();
  for (size_t t = 0; t < unmatched.size(); ++t) {
    if (unmatched[t] > 0) {
      spdlog::warn("{}: {} image(s) of {} matched no set within {} s", o.bag, unmatched[t],
                   o.topics[t], o.slop);
    }
  }
}

}  // namespace

bool writes_bag(const RunOptions& run) {
  const std::string& out = run.out;
  return out.size() > 4 && out.compare(out.size() - 4, 4, ".bag") == 0;
}

void run_bag(const BagRunOptions& o, const RunOptions& run, std::unique_ptr<RigGeometry> rig,
             const Rectifier* rectifier, const BagMethodFactory& make_method) {
  BagFrames frames(o.bag, o.topics, o.slop, o.shard, o.layout);
  // Raw cameras' views (image_raw) are rectified by the calibration, or else by their camera_info.
  const std::unique_ptr<Rectifier> by_info = camera_info_rectification(o, frames, rectifier);
  if (by_info) rectifier = by_info.get();
  if (!rig && frames.rig()) rig = std::make_unique<RigGeometry>(*frames.rig());
  const std::unique_ptr<DisparityMethod> method = make_method(rig.get());
  // The bag is read once, in order: each set's Left header is kept from its reading (the
  // pipeline's reader) to its writing (its writer).
  std::mutex headers_mutex;
  std::deque<std_msgs::Header> headers;
  const bool into_bag = writes_bag(run);
  const FrameSource source = [&]() -> std::optional<StreamFrame> {
    std::optional<std::pair<Sample, std_msgs::Header>> set = frames.next();
    if (!set) return std::nullopt;
    if (into_bag) {
      const std::lock_guard<std::mutex> lock(headers_mutex);
      headers.push_back(set->second);
    }
    return StreamFrame{std::move(set->first), 0, ""};
  };
  std::unique_ptr<BagWriter> out;
  std::function<void(const Prediction&)> write;
  if (into_bag) {
    if (!rig) {
      throw Error(run.out +
                  ": a bag's messages need the rig's geometry: the bag holds no "
                  "camera_info beside " +
                  o.topics.front() + "; give --rig or --calib");
    }
    out = std::make_unique<BagWriter>(run.out, "/tristereo");
    write = [&](const Prediction& p) {
      std_msgs::Header header;
      {
        const std::lock_guard<std::mutex> lock(headers_mutex);
        header = headers.front();
        headers.pop_front();
      }
      out->write(header, p.disparity, p.confidence, p.sample.left, *rig, method->maxdisp(),
                 method_info(method->kind()).resolution, run.outputs.max_depth);
    };
  }
  report_stream(run_stream(*method, source, frames.left_frames(), rectifier, rig.get(), run, write),
                *method, run);
  if (out) out->close();
  warn_unmatched(o, frames);
}

}  // namespace tristereo::ros_bridge
