#pragma once

// The ROS 1 node: three (or two) camera topics in, the tool's disparity out as the messages ROS's
// stereo consumers read. Images are matched by stamp; one worker computes the newest set while
// the callbacks keep receiving, so a node that falls behind drops the older sets (counted) and
// never queues latency.

#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "calib/calibration.h"
#include "core/bounded_queue.h"
#include "core/rig.h"
#include "core/stamp_matcher.h"
#include "infer/disparity_method.h"
#include "infer/network_loading.h"
#include "infer/network_method.h"

namespace tristereo::ros_bridge {

// The node's private parameters (~name), with the defaults of `tristereo infer`.
struct NodeSettings {
  MethodSettings method;  // ~method, ~maxdisp (classical range), infer/method_options.h's
  NetworkFiles network;   // ~weights, ~pair_weights, ~maxdisp (the network's)
  std::string precision = "auto";
  PredictorSettings predictor;  // the network's pipeline, as infer's defaults
  int threads = 0;              // 0: all cores
  double min_confidence = 0;    // pixels below it are published as unknown
  double slop = 0.01;           // s: the largest spread of stamps fused into one set
  bool pair = false;            // two cameras: left and right topics only
  // ~layout: inline, or l-shaped (a top camera above Left in place of middle; its camera_info's
  // P[7] gives the vertical baseline).
  RigLayout layout = RigLayout::kInline;
  std::string calib, rig;  // raw views rectified by a calibration; or a rig.json
  bool raw = false;        // image_raw rectified by the camera_info's D, K, R, P
  // "raw": sensor_msgs/Image on image_rect (image_raw with ~calib or ~raw); "compressed": their
  // .../compressed topics (sensor_msgs/CompressedImage, JPEG or PNG), decoded by the node.
  std::string transport = "raw";
  double max_depth = 100;   // m, for the point cloud
  bool seed_range = false;  // ~seed_range: each classical search covers what the last frame needed
};

// Reads and checks the parameters under `private_nh`; an unknown name or a nonsense value is an
// Error that names it.
NodeSettings read_node_settings(const ros::NodeHandle& private_nh);

class TrinocularNode {
 public:
  TrinocularNode(ros::NodeHandle nh, NodeSettings settings);
  ~TrinocularNode();  // the worker finishes its set and stops

 private:
  static constexpr int kMaxStreams = 3;
  // One matched set: each stream's image and the camera_info last received on it.
  struct FrameSet {
    std::array<sensor_msgs::ImageConstPtr, kMaxStreams> images;
    std::array<sensor_msgs::CameraInfoConstPtr, kMaxStreams> infos;
  };

  void on_image(int stream, const sensor_msgs::ImageConstPtr& image);
  void work();
  void process(const FrameSet& set);
  RigGeometry geometry(const FrameSet& set) const;
  const Rectifier* rectifier_for(const FrameSet& set);
  void publish_diagnostics(double frame_seconds, const std::string& error);
  std::string camera_name(int stream) const;  // left, middle (top), right

  NodeSettings settings_;
  int streams_;
  std::array<int, kMaxStreams> camera_;  // stream -> camera (0 Left, 1 Middle or Top, 2 Right)
  std::array<std::string, kMaxStreams> topic_;
  std::unique_ptr<Rectifier> rectifier_;  // ~calib's; or (~raw) that of info_rectified_
  std::array<sensor_msgs::CameraInfo, kMaxStreams> info_rectified_;  // the worker's
  std::optional<RigGeometry> rig_;  // from ~rig or ~calib; else each set's camera_info
  std::string geometry_source_;     // ~calib, ~rig or "the camera_info", for messages

  ros::NodeHandle nh_;
  std::array<ros::Subscriber, kMaxStreams> image_sub_, info_sub_;
  ros::Publisher disparity_pub_, depth_pub_, confidence_pub_, points_pub_, diagnostics_pub_;

  std::mutex match_mutex_;  // the matcher and the latest infos (the callbacks' state)
  StampMatcher<sensor_msgs::ImageConstPtr> matcher_;
  std::array<sensor_msgs::CameraInfoConstPtr, kMaxStreams> latest_info_;

  BoundedQueue<FrameSet> pending_{1};  // the newest matched set; an older one is dropped
  std::atomic<int64_t> dropped_busy_{0}, frames_{0}, failed_{0};

  // Built once with the node: every frame carries its own rig (Sample::rig_ratio), so a
  // camera_info that changes the ratio changes no method and loads no weights.
  std::unique_ptr<DisparityMethod> method_;
  StreamRangeSeed seed_;  // ~seed_range: the worker's stream
  std::thread worker_;
};

}  // namespace tristereo::ros_bridge
