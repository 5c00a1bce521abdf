#pragma once

// A recorded drive (a ROS 1 bag) in and out of `tristereo infer --bag`: the image topics matched
// by their header stamps as the node matches them (core/stamp_matcher.h), one sample per set,
// read once and as the stream asks for them, so that a long drive is never held in memory; and
// the node's messages written to a bag of their own, stamped as the views were.

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/Header.h>

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/calibration.h"
#include "core/rig.h"
#include "core/stamp_matcher.h"
#include "data/sample.h"
#include "data/shard.h"

namespace tristereo::ros_bridge {

// A bag's sets, read in one pass: the image topics' messages in the order they were recorded,
// each read once, matched by their header stamps; a set's views are decoded when it is complete.
class BagFrames {
 public:
  // `topics`: Left, Middle, Right image topics, or Left, Right for a stereo pair. `shard`: the
  // part of the bag whose Left frames are the shard's block of all Left frames (by recording
  // time; data/shard.h), read from a little before its first to a little after its last. Throws
  // Error naming the file: unreadable, a topic it lacks (with those it holds), a topic that is
  // neither sensor_msgs/Image nor sensor_msgs/CompressedImage (the topics may mix both).
  // `layout`: the rig's (the second of three topics is Top on an L-shaped rig, and its
  // camera_info gives the vertical baseline); none given: the one the second topic's
  // camera_info says (layout_of_second_camera), in line where the bag holds none.
  BagFrames(const std::string& path, const std::vector<std::string>& topics, double slop,
            Shard shard = {}, std::optional<RigLayout> layout = std::nullopt);
  ~BagFrames();

  // The next set: its views (id: the Left stamp, seconds with nanoseconds) and the Left image's
  // header (its stamp and frame); nothing after the last. Throws Error naming the file and topic
  // where a message cannot be read; at the end, where the part held no set at all.
  std::optional<std::pair<Sample, std_msgs::Header>> next();
  // The part's Left frames: the most sets it can give.
  int64_t left_frames() const { return left_frames_; }

  // The rig that the first camera_info beside each image topic (`<namespace>/camera_info`)
  // describes; nothing where the bag holds none.
  const std::optional<RigGeometry>& rig() const { return rig_; }
  // The rectification of raw views that the same camera_infos describe (D, K, R, P:
  // rectifier_from_camera_info); nothing where the bag holds none.
  std::unique_ptr<Rectifier> camera_info_rectifier() const;
  // Whether every camera_info gives its raw camera's K (ROS leaves it 0 for an uncalibrated one).
  bool camera_info_has_intrinsics() const;
  // Frames of each topic read so far that matched no set.
  const std::vector<int64_t>& unmatched() const;

 private:
  struct Message;  // one image message as read, either kind
  void read_camera_info(const std::vector<std::string>& info_topics);
  Sample sample_of(const std::vector<std::shared_ptr<const Message>>& set) const;

  std::string path_;
  std::vector<std::string> topics_;
  double slop_;
  std::optional<RigLayout> layout_;
  std::unique_ptr<rosbag::Bag> bag_;
  std::unique_ptr<rosbag::View> view_;  // the image topics over the part's time
  std::optional<rosbag::View::iterator> at_;
  ros::Time first_, end_;  // the part's Left frames were recorded in [first_, end_)
  bool last_part_ = true;  // end_ is open
  int64_t left_frames_ = 0, sets_ = 0;
  std::unique_ptr<StampMatcher<std::shared_ptr<const Message>>> matcher_;
  std::optional<RigGeometry> rig_;
  std::vector<sensor_msgs::CameraInfoConstPtr> infos_;  // the first beside each topic
};

// The node's messages for each set (disparity, depth, points2, confidence under `ns`) into a new
// bag, written whole: to a temporary name, renamed when closed.
class BagWriter {
 public:
  BagWriter(const std::string& path, std::string ns);
  ~BagWriter();  // an unclosed writer (an error on the way) leaves no bag behind
  void write(const std_msgs::Header& header, const cv::Mat& disparity, const cv::Mat& confidence,
             const cv::Mat& left, const RigGeometry& rig, double maxdisp, double delta_d,
             double max_depth);
  void close();

 private:
  std::string path_, temporary_, ns_;
  std::unique_ptr<rosbag::Bag> bag_;
};

}  // namespace tristereo::ros_bridge
