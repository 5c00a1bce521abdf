#include "ros/bag_frames.h"

#include <fmt/format.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_target.h"
#include "core/stamp_matcher.h"
#include "data/image_io.h"
#include "ros/ros_messages.h"

namespace tristereo::ros_bridge {

namespace {

constexpr const char* kImage = "sensor_msgs/Image";
constexpr const char* kCompressed = "sensor_msgs/CompressedImage";

// `<namespace>/camera_info` beside an image topic `<namespace>/image_rect` (or its
// `<namespace>/image_rect/compressed`).
std::string camera_info_topic(std::string image_topic) {
  const std::string compressed = "/compressed";
  if (image_topic.size() > compressed.size() &&
      image_topic.compare(image_topic.size() - compressed.size(), compressed.size(), compressed) ==
          0) {
    image_topic.resize(image_topic.size() - compressed.size());
  }
  const size_t slash = image_topic.rfind('/');
  return (slash == std::string::npos ? std::string() : image_topic.substr(0, slash + 1)) +
         "camera_info";
}

std::string joined(const std::set<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "no topics" : s;
}

}  // namespace

struct BagFrames::Message {
  std_msgs::Header header;
  sensor_msgs::ImageConstPtr image;  // one of the two
  sensor_msgs::CompressedImageConstPtr compressed;
  ros::Time recorded;
};

BagFrames::BagFrames(const std::string& path, const std::vector<std::string>& topics, double slop,
                     Shard shard, std::optional<RigLayout> layout)
    : path_(path),
      topics_(topics),
      slop_(slop),
      layout_(layout),
      bag_(std::make_unique<rosbag::Bag>()) {
  if (topics.size() != 2 && topics.size() != 3) {
    throw Error(
        fmt::format("{}: give 3 image topics (Left, Middle or Top, Right) or 2 (a stereo pair), "
                    "not {}",
                    path, topics.size()));
  }
  for (size_t a = 0; a < topics.size(); ++a) {
    for (size_t b = a + 1; b < topics.size(); ++b) {
      if (topics[a] == topics[b]) {
        throw Error(
            fmt::format("{}: the topic {} is given twice in --topics: each view needs "
                        "its own camera's topic",
                        path, topics[a]));
      }
    }
  }
  try {
    bag_->open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw Error(path + ": not a readable ROS 1 bag (" + e.what() + ")");
  }
  note_input(path);
  std::set<std::string> held;
  std::map<std::string, std::string> types;
  for (const rosbag::ConnectionInfo* c : rosbag::View(*bag_).getConnections()) {
    held.insert(c->topic);
    types[c->topic] = c->datatype;
  }
  std::vector<std::string> info_topics;
  for (const std::string& t : topics) {
    info_topics.push_back(camera_info_topic(t));
    if (held.count(t) == 0)
      throw Error(fmt::format("{}: no topic {} (it holds {})", path, t, joined(held)));
    if (types[t] != kImage && types[t] != kCompressed) {
      throw Error(fmt::format("{}: topic {} holds {}, not {} or {}", path, t, types[t], kImage,
                              kCompressed));
    }
  }
  if (std::all_of(info_topics.begin(), info_topics.end(),
                  [&](const std::string& t) { return held.count(t) > 0; })) {
    read_camera_info(info_topics);
  }
  // The Left frames' recording times come from the bag's index: no message is read for them.
  std::vector<ros::Time> left;
  for (const rosbag::MessageInstance& m : rosbag::View(*bag_, rosbag::TopicQuery(topics[0]))) {
    left.push_back(m.getTime());
  }
  const auto [begin, end] = shard_range(left.size(), shard);
  left_frames_ = static_cast<int64_t>(end - begin);
  matcher_ = std::make_unique<StampMatcher<std::shared_ptr<const Message>>>(
      static_cast<int>(topics.size()), slop, 64);
  if (begin == end) return;  // an empty part
  first_ = left[begin];
  last_part_ = end == left.size();
  if (!last_part_) end_ = left[end];
  // A part's sets hold the other cameras' frames recorded about when its Left frames were: its
  // view starts and ends a margin beyond them (the frames of the neighbours' sets in it are read
  // and their sets left to those parts).
  const double margin = 2.0 + slop;
  const ros::Time from =
      begin == 0 || first_.toSec() <= margin ? ros::TIME_MIN : first_ - ros::Duration(margin);
  const ros::Time to = last_part_ ? ros::TIME_MAX : end_ + ros::Duration(margin);
  view_ = std::make_unique<rosbag::View>(*bag_, rosbag::TopicQuery(topics), from, to);
  at_ = view_->begin();
}

BagFrames::~BagFrames() = default;

// The first camera_info of each topic: the view stops there, so only the bag's first chunks are
// read for it.
void BagFrames::read_camera_info(const std::vector<std::string>& info_topics) {
  infos_.assign(topics_.size(), nullptr);
  size_t found = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(*bag_, rosbag::TopicQuery(info_topics))) {
    for (size_t s = 0; s < topics_.size(); ++s) {
      if (m.getTopic() == info_topics[s] && !infos_[s]) {
        infos_[s] = m.instantiate<sensor_msgs::CameraInfo>();
        found += infos_[s] != nullptr;
      }
    }
    if (found == topics_.size()) break;
  }
  if (found < topics_.size()) return;
  // infos_[1] is Middle's (Top's), or a pair's Right, which stands for both.
  if (topics_.size() == 2) layout_ = RigLayout::kInline;
  if (!layout_) layout_ = layout_of_second_camera(*infos_[1]);
  rig_ = rig_from_camera_info(*infos_[0], *infos_[1], *infos_.back(),
                              path_ + ": the camera_info beside " + topics_.front(), *layout_);
}

std::optional<std::pair<Sample, std_msgs::Header>> BagFrames::next() {
  while (view_ && *at_ != view_->end()) {
    const rosbag::MessageInstance& m = **at_;
    const size_t s = static_cast<size_t>(std::find(topics_.begin(), topics_.end(), m.getTopic()) -
                                         topics_.begin());
    auto message = std::make_shared<Message>();
    if ((message->image = m.instantiate<sensor_msgs::Image>())) {
      message->header = message->image->header;
    } else if ((message->compressed = m.instantiate<sensor_msgs::CompressedImage>())) {
      message->header = message->compressed->header;
    } else {
      throw Error(fmt::format("{}: a message on {} cannot be read", path_, m.getTopic()));
    }
    message->recorded = m.getTime();
    ++*at_;
    const std::optional<std::vector<std::shared_ptr<const Message>>> set =
        matcher_->add(static_cast<int>(s), message->header.stamp.toSec(), message);
    if (!set) continue;
    const ros::Time left = set->front()->recorded;
    if (left < first_ || (!last_part_ && left >= end_)) continue;  // a neighbour part's set
    ++sets_;
    return std::make_pair(sample_of(*set), set->front()->header);
  }
  if (sets_ == 0 && left_frames_ > 0) {
    throw Error(fmt::format("{}: no set of images on {} with stamps within {} s of each other",
                            path_, topics_.front() + " ... " + topics_.back(), slop_));
  }
  return std::nullopt;
}

Sample BagFrames::sample_of(const std::vector<std::shared_ptr<const Message>>& set) const {
  auto view = [&](size_t topic) {
    const Message& m = *set[topic];
    return m.image ? view_from_message(*m.image, topics_[topic])
                   : view_from_compressed(*m.compressed, topics_[topic]);
  };
  std::vector<cv::Mat> views;
  for (size_t t = 0; t < topics_.size(); ++t) views.push_back(view(t));
  return positional_sample(
      fmt::format("{}.{:09d}", set[0]->header.stamp.sec, set[0]->header.stamp.nsec), views, topics_,
      layout_.value_or(RigLayout::kInline));
}

const std::vector<int64_t>& BagFrames::unmatched() const { return matcher_->discarded(); }

bool BagFrames::camera_info_has_intrinsics() const {
  return rig_ && std::all_of(infos_.begin(), infos_.end(), [](const auto& i) {
           return std::any_of(i->K.begin(), i->K.end(), [](double k) { return k != 0; });
         });
}

std::unique_ptr<Rectifier> BagFrames::camera_info_rectifier() const {
  if (!rig_) return nullptr;  // not every topic has its camera_info
  return rectifier_from_camera_info(*infos_[0], *infos_[1], *infos_.back(),
                                    path_ + ": the camera_info beside " + topics_.front());
}

BagWriter::BagWriter(const std::string& path, std::string ns)
    : path_(output_target(path)),
      temporary_(temporary_path(path_)),
      ns_(std::move(ns)),
      bag_(std::make_unique<rosbag::Bag>()) {
  try {
    bag_->open(temporary_, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    throw Error(path + ": cannot write a bag (" + e.what() + ")");
  }
}

BagWriter::~BagWriter() {
  if (!bag_) return;
  bag_->close();
  std::remove(temporary_.c_str());
}

void BagWriter::write(const std_msgs::Header& header, const cv::Mat& disparity,
                      const cv::Mat& confidence, const cv::Mat& left, const RigGeometry& rig,
                      double maxdisp, double delta_d, double max_depth) {
  const ros::Time t = header.stamp;
  bag_->write(ns_ + "/disparity", t, disparity_message(disparity, rig, maxdisp, delta_d, header));
  bag_->write(ns_ + "/depth", t, float_image_message(depth_with_nan(disparity, rig), header));
  if (!confidence.empty())
    bag_->write(ns_ + "/confidence", t, float_image_message(confidence, header));
  bag_->write(ns_ + "/points2", t, point_cloud_message(disparity, left, rig, max_depth, header));
}

void BagWriter::close() {
  bag_->close();
  bag_.reset();
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    std::remove(temporary_.c_str());
    throw Error(path_ + ": cannot rename " + temporary_ + " over it");
  }
}

}  // namespace tristereo::ros_bridge
