#pragma once

// A recorded drive (a ROS 1 bag) in and out of `tristereo infer --bag`: the image topics matched
// by their header stamps as the node matches them (core/stamp_matcher.h), one sample per set,
// read when asked for so that a long drive is never held in memory; and the node's messages
// written to a bag of their own, stamped as the views were.

#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/Header.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/calibration.h"
#include "core/rig.h"
#include "data/datasets.h"

namespace tristereo::ros_bridge {

class BagFrames : public Dataset {
 public:
  // `topics`: Left, Middle, Right image topics, or Left, Right for a stereo pair. Throws Error
  // naming the file: unreadable, a topic it lacks (with those it holds), a topic that is neither
  // sensor_msgs/Image nor sensor_msgs/CompressedImage (the topics may mix both), no set of
  // stamps within `slop` seconds.
  BagFrames(const std::string& path, const std::vector<std::string>& topics, double slop);
  ~BagFrames() override;

  size_t size() const override { return sets_.size(); }
  // Set `index`'s views (id: the Left stamp, seconds with nanoseconds).
  Sample get(size_t index) const override;
  std::string kind() const override { return "bag"; }

  // The Left image's header of set `index` (its stamp and frame).
  const std_msgs::Header& header(size_t index) const { return sets_.at(index).front().header; }
  // The rig that the first camera_info beside each image topic (`<namespace>/camera_info`)
  // describes; nothing where the bag holds none.
  const std::optional<RigGeometry>& rig() const { return rig_; }
  // The rectification of raw views that the same camera_infos describe (D, K, R, P:
  // rectifier_from_camera_info); nothing where the bag holds none.
  std::unique_ptr<Rectifier> camera_info_rectifier() const;
  // Whether every camera_info gives its raw camera's K (ROS leaves it 0 for an uncalibrated one).
  bool camera_info_has_intrinsics() const;
  // Frames of each topic that matched no set.
  const std::vector<int64_t>& unmatched() const { return unmatched_; }

 private:
  struct Message {  // where one image lies in the bag, and its header
    ros::Time recorded;
    std_msgs::Header header;
  };
  cv::Mat read_view(size_t topic, const Message& m) const;

  std::string path_;
  std::vector<std::string> topics_;
  std::unique_ptr<rosbag::Bag> bag_;
  std::vector<std::vector<Message>> sets_;  // per set, per topic
  std::optional<RigGeometry> rig_;
  std::vector<sensor_msgs::CameraInfoConstPtr> infos_;  // the first beside each topic
  std::vector<int64_t> unmatched_;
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
