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

// The header of an image message of either kind; nothing where it is of neither.
std::optional<std_msgs::Header> image_header(const rosbag::MessageInstance& m) {
  if (const auto image = m.instantiate<sensor_msgs::Image>()) return image->header;
  if (const auto image = m.instantiate<sensor_msgs::CompressedImage>()) return image->header;
  return std::nullopt;
}

// The view of an image message of either kind stamped `stamp`; nothing where it is not.
std::optional<cv::Mat> view_stamped(const rosbag::MessageInstance& m, const ros::Time& stamp,
                                    const std::string& topic) {
  if (const auto image = m.instantiate<sensor_msgs::Image>()) {
    if (image->header.stamp == stamp) return view_from_message(*image, topic);
  } else if (const auto image = m.instantiate<sensor_msgs::CompressedImage>()) {
    if (image->header.stamp == stamp) return view_from_compressed(*image, topic);
  }
  return std::nullopt;
}

}  // namespace

BagFrames::BagFrames(const std::string& path, const std::vector<std::string>& topics, double slop)
    : path_(path), topics_(topics), bag_(std::make_unique<rosbag::Bag>()) {
  if (topics.size() != 2 && topics.size() != 3) {
    throw Error(
        fmt::format("{}: give 3 image topics (Left, Middle, Right) or 2 (a stereo pair), "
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
  std::vector<std::string> queried = topics, info_topics;
  std::vector<sensor_msgs::CameraInfoConstPtr>& infos = infos_;
  infos.resize(topics.size());
  for (const std::string& t : topics) {
    info_topics.push_back(camera_info_topic(t));
    if (held.count(t) == 0)
      throw Error(fmt::format("{}: no topic {} (it holds {})", path, t, joined(held)));
    if (types[t] != kImage && types[t] != kCompressed) {
      throw Error(fmt::format("{}: topic {} holds {}, not {} or {}", path, t, types[t], kImage,
                              kCompressed));
    }
    if (held.count(info_topics.back())) queried.push_back(info_topics.back());
  }
  StampMatcher<Message> matcher(static_cast<int>(topics.size()), slop, 64);
  for (const rosbag::MessageInstance& m : rosbag::View(*bag_, rosbag::TopicQuery(queried))) {
    for (size_t s = 0; s < topics.size(); ++s) {
      if (m.getTopic() == info_topics[s] && !infos[s]) {
        infos[s] = m.instantiate<sensor_msgs::CameraInfo>();
      }
      if (m.getTopic() != topics[s]) continue;
      const std::optional<std_msgs::Header> header = image_header(m);
      if (!header) throw Error(fmt::format("{}: a message on {} cannot be read", path, topics[s]));
      std::optional<std::vector<Message>> set =
          matcher.add(static_cast<int>(s), header->stamp.toSec(), Message{m.getTime(), *header});
      if (set) sets_.push_back(std::move(*set));
    }
  }
  unmatched_ = matcher.discarded();
  if (sets_.empty()) {
    throw Error(fmt::format("{}: no set of images on {} with stamps within {} s of each other",
                            path, topics.front() + " ... " + topics.back(), slop));
  }
  if (std::all_of(infos.begin(), infos.end(), [](const auto& i) { return i != nullptr; })) {
    // infos[1] is Middle's, or a pair's Right, which stands for both.
    rig_ = rig_from_camera_info(*infos[0], *infos[1], *infos.back(),
                                path + ": the camera_info beside " + topics.front());
  }
}

BagFrames::~BagFrames() = default;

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

cv::Mat BagFrames::read_view(size_t topic, const Message& m) const {
  for (const rosbag::MessageInstance& i :
       rosbag::View(*bag_, rosbag::TopicQuery(topics_[topic]), m.recorded, m.recorded)) {
    if (std::optional<cv::Mat> view = view_stamped(i, m.header.stamp, topics_[topic])) {
      return *view;
    }
  }
  throw Error(fmt::format("{}: the image of {} stamped {} vanished", path_, topics_[topic],
                          m.header.stamp.toSec()));
}

Sample BagFrames::get(size_t index) const {
  const std::vector<Message>& set = sets_.at(index);
  Sample s;
  s.id = fmt::format("{}.{:09d}", set[0].header.stamp.sec, set[0].header.stamp.nsec);
  s.left = read_view(0, set[0]);
  s.right = read_view(topics_.size() - 1, set.back());
  check_same_size(s.left, topics_.front(), s.right, topics_.back());
  if (topics_.size() == 2) {
    s.make_pair();
  } else {
    s.middle = read_view(1, set[1]);
    check_same_size(s.left, topics_.front(), s.middle, topics_[1]);
  }
  return s;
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
