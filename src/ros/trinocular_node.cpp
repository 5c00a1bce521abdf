#include "ros/trinocular_node.h"

#include <ATen/Parallel.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <stereo_msgs/DisparityImage.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>

#include "core/clock.h"
#include "core/disparity_range.h"
#include "core/error.h"
#include "core/threads.h"
#include "data/image_io.h"
#include "infer/bundled_data.h"
#include "infer/cost_network_file.h"
#include "infer/method_options.h"
#include "infer/predictor_options.h"
#include "ros/ros_messages.h"
#include "run/frame_prediction.h"

namespace tristereo::ros_bridge {

namespace {

const char* const kCameraNames[3] = {"left", "middle", "right"};

// ~name into `value` where set; a value of another type is an Error naming it.
template <class T>
void read_param(const ros::NodeHandle& nh, const std::string& name, T& value) {
  if (!nh.hasParam(name)) return;
  if (!nh.getParam(name, value)) {
    throw Error(
        fmt::format("parameter {}/{}: not a value of the expected type", nh.getNamespace(), name));
  }
}

// ~name as the text a setting of infer/method_options.h reads: a string as it is, a number or a
// boolean written out; nullopt where it is not set.
std::optional<std::string> param_text(const ros::NodeHandle& nh, const std::string& name) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(name, v)) return std::nullopt;
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return switch_text(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return fmt::format("{}", static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString:
      return static_cast<std::string>(v);
    default:
      throw Error(fmt::format("parameter {}/{}: not a value of the expected type",
                              nh.getNamespace(), name));
  }
}

// Every row of a settings table (infer/setting_option.h) given as ~name, checked by the row.
template <class Settings>
void read_settings(const ros::NodeHandle& nh, const std::vector<SettingOption<Settings>>& rows,
                   Settings& settings) {
  for (const SettingOption<Settings>& row : rows) {
    if (const auto text = param_text(nh, row.name)) {
      row.set(settings, *text, "parameter " + nh.getNamespace() + "/" + row.name);
    }
  }
}

void check(bool ok, const ros::NodeHandle& nh, const std::string& name, const std::string& what) {
  if (!ok) throw Error(fmt::format("parameter {}/{}: {}", nh.getNamespace(), name, what));
}

}  // namespace

NodeSettings read_node_settings(const ros::NodeHandle& nh) {
  // The node's own, and every classical setting of the table (the same as infer's and Python's).
  std::set<std::string> known = {
      "method",         "maxdisp",   "weights", "pair_weights", "precision", "threads",
      "min_confidence", "slop",      "pair",    "calib",        "rig",       "max_depth",
      "seed_range",     "transport", "raw",     "layout"};
  for (const std::string& name : method_option_names()) known.insert(name);
  for (const std::string& name : predictor_option_names()) known.insert(name);
  std::vector<std::string> names;
  nh.getParamNames(names);
  const std::string prefix = nh.getNamespace() + "/";
  for (const std::string& n : names) {
    if (n.rfind(prefix, 0) != 0) continue;
    const std::string key = n.substr(prefix.size());
    if (key.find('/') == std::string::npos && known.count(key) == 0) {
      throw Error(
          fmt::format("parameter {}: unknown (the node takes {})", n, fmt::join(known, ", ")));
    }
  }
  NodeSettings s;
  s.method = front_end_method_settings();
  s.predictor = front_end_predictor_settings();  // as infer's
  int maxdisp = 0;
  std::string method = method_name(s.method.method);
  read_param(nh, "method", method);
  s.method.method = parse_method(method, "parameter " + nh.getNamespace() + "/method");
  read_param(nh, "maxdisp", maxdisp);
  read_settings(nh, method_options(), s.method);
  read_settings(nh, predictor_options(), s.predictor);
  read_param(nh, "seed_range", s.seed_range);
  read_param(nh, "weights", s.network.weights);
  read_param(nh, "pair_weights", s.network.pair_weights);
  read_param(nh, "precision", s.precision);
  read_param(nh, "threads", s.threads);
  read_param(nh, "min_confidence", s.min_confidence);
  read_param(nh, "slop", s.slop);
  read_param(nh, "pair", s.pair);
  read_param(nh, "calib", s.calib);
  read_param(nh, "rig", s.rig);
  read_param(nh, "max_depth", s.max_depth);
  read_param(nh, "transport", s.transport);
  read_param(nh, "raw", s.raw);
  std::string layout = "inline";
  read_param(nh, "layout", layout);
  check(layout == "inline" || layout == "l-shaped", nh, "layout",
        "inline or l-shaped, not '" + layout + "'");
  s.layout = parse_rig_layout(layout);
  check(maxdisp >= 0 && maxdisp <= 1024 && maxdisp % 16 == 0, nh, "maxdisp",
        fmt::format("a multiple of 16 in [0, 1024] px (0: the weights' own; {} for sgbm and "
                    "tri-sgm)",
                    kDefaultMaxdisp));
  // As `infer`: the network runs at its weights' range unless one is given, the classical
  // methods at the one default range.
  s.network.maxdisp = maxdisp;
  s.method.range = maxdisp > 0 ? maxdisp : kDefaultMaxdisp;  // the network: its weights' own
  s.method = s.method.loaded();
  s.method.validate();
  s.predictor = s.predictor.loaded();
  s.predictor.validate();
  const MethodInfo& info = method_info(s.method.method);
  check(!s.seed_range || info.classical, nh, "seed_range",
        "for the classical methods (sgbm, tri-sgm), not net");
  parse_precision(s.precision);  // an Error naming the value
  check(s.threads >= 0 && s.threads <= kMaxThreads, nh, "threads",
        fmt::format("in [0, {}] (0: all cores)", kMaxThreads));
  check(s.min_confidence >= 0 && s.min_confidence <= 1, nh, "min_confidence", "in [0, 1]");
  check(s.slop >= 0 && std::isfinite(s.slop), nh, "slop", "seconds, finite and >= 0");
  check(s.max_depth > 0 && std::isfinite(s.max_depth), nh, "max_depth", "metres, > 0");
  check(s.transport == "raw" || s.transport == "compressed", nh, "transport",
        "raw or compressed, not '" + s.transport + "'");
  check(s.calib.empty() || s.rig.empty(), nh, "rig",
        "give ~calib or ~rig, not both (a calibration holds its rectified rig)");
  check(!s.raw || (s.calib.empty() && s.rig.empty()), nh, "raw",
        "rectifies image_raw by the camera_info: give it without ~calib and ~rig (~calib "
        "rectifies image_raw by the calibration)");
  check(s.min_confidence == 0 || info.has_confidence, nh, "min_confidence",
        "needs a method with a confidence (net, tri-sgm)");
  return s;
}

TrinocularNode::TrinocularNode(ros::NodeHandle nh, NodeSettings settings)
    : settings_(std::move(settings)),
      streams_(settings_.pair ? 2 : 3),
      camera_(settings_.pair ? std::array<int, 3>{0, 2, -1} : std::array<int, 3>{0, 1, 2}),
      nh_(nh),
      matcher_(streams_, settings_.slop) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(settings_.threads > 0 ? settings_.threads : cores);
  set_tool_threads(settings_.threads);
  if (!settings_.calib.empty()) {
    const TrinocularCalibration calibration = read_calibration(settings_.calib);
    rectifier_ = std::make_unique<Rectifier>(calibration);
    rig_ = calibration.rig();
  } else if (!settings_.rig.empty()) {
    rig_ = read_rig(settings_.rig);
  }
  if (rig_ && rig_->layout != settings_.layout) {
    throw Error(fmt::format("{} describes an {} rig, but ~layout is {}",
                            settings_.calib.empty() ? settings_.rig : settings_.calib,
                            rig_layout_name(rig_->layout), rig_layout_name(settings_.layout)));
  }
  const std::string kind = rectifier_ || settings_.raw ? "image_raw" : "image_rect";
  for (int s = 0; s < streams_; ++s) {
    const std::string camera = camera_name(s);
    if (settings_.transport == "compressed") {
      topic_[s] = nh_.resolveName(camera + "/" + kind + "/compressed");
      // Decoded here into the image it was: the rest of the node reads one kind of message.
      image_sub_[s] = nh_.subscribe<sensor_msgs::CompressedImage>(
          camera + "/" + kind + "/compressed", 2,
          [this, s](const sensor_msgs::CompressedImageConstPtr& image) {
            try {
              on_image(s, image_from_compressed(*image, topic_[s]));
            } catch (const std::exception& e) {
              ++failed_;
              ROS_ERROR_THROTTLE(5, "tristereo_node: %s", e.what());
            }
          });
    } else {
      topic_[s] = nh_.resolveName(camera + "/" + kind);
      image_sub_[s] = nh_.subscribe<sensor_msgs::Image>(
          camera + "/" + kind, 2,
          [this, s](const sensor_msgs::ImageConstPtr& image) { on_image(s, image); });
    }
    if (!rig_) {
      info_sub_[s] = nh_.subscribe<sensor_msgs::CameraInfo>(
          camera + "/camera_info", 2, [this, s](const sensor_msgs::CameraInfoConstPtr& info) {
            const std::lock_guard<std::mutex> lock(match_mutex_);
            latest_info_[s] = info;
          });
    }
  }
  disparity_pub_ = nh_.advertise<stereo_msgs::DisparityImage>("disparity", 1);
  depth_pub_ = nh_.advertise<sensor_msgs::Image>("depth", 1);
  confidence_pub_ = nh_.advertise<sensor_msgs::Image>("confidence", 1);
  points_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("points2", 1);
  diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 1);
  // The network is loaded before the first frame, once: the weights serve every ratio.
  method_ = make_disparity_method(settings_.method, [&] {
    const std::string& weights = settings_.network.weights;
    ROS_INFO("%s: the network's weights %s", ros::this_node::getName().c_str(),
             (weights.empty() ? bundled_weights_path() : weights).c_str());
    return network_method(load_predictor(settings_.network, parse_precision(settings_.precision),
                                         settings_.predictor));
  });
  std::string topics;
  for (int s = 0; s < streams_; ++s) topics += " " + topic_[s];
  geometry_source_ = !settings_.calib.empty() ? settings_.calib
                     : !settings_.rig.empty() ? settings_.rig
                     : settings_.raw          ? "the camera_info (D, K, R, P)"
                                              : "the camera_info";
  ROS_INFO("tristereo_node: method %s on%s, stamps within %g s; geometry from %s",
           method_name(settings_.method.method), topics.c_str(), settings_.slop,
           geometry_source_.c_str());
  worker_ = std::thread([this] { work(); });
}

TrinocularNode::~TrinocularNode() {
  pending_.close();
  if (worker_.joinable()) worker_.join();
}

void TrinocularNode::on_image(int stream, const sensor_msgs::ImageConstPtr& image) {
  FrameSet set;
  {
    const std::lock_guard<std::mutex> lock(match_mutex_);
    std::optional<std::vector<sensor_msgs::ImageConstPtr>> matched =
        matcher_.add(stream, image->header.stamp.toSec(), image);
    if (!matched) return;
    for (int s = 0; s < streams_; ++s) {
      set.images[s] = (*matched)[s];
      set.infos[s] = latest_info_[s];
    }
  }
  dropped_busy_ += pending_.push_latest(std::move(set));
}

void TrinocularNode::work() {
  while (std::optional<FrameSet> set = pending_.pop()) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string error;
    try {
      process(*set);
      ++frames_;
    } catch (const std::exception& e) {
      ++failed_;
      error = e.what();
      ROS_ERROR_THROTTLE(5, "tristereo_node: %s", e.what());
    }
    publish_diagnostics(seconds_since(t0), error);
  }
}

RigGeometry TrinocularNode::geometry(const FrameSet& set) const {
  if (rig_) return *rig_;
  for (int s = 0; s < streams_; ++s) {
    if (!set.infos[s]) {
      throw Error("no camera_info received on " + nh_.resolveName(camera_name(s) + "/camera_info") +
                  " yet: the rig's geometry is unknown (or give ~rig or ~calib)");
    }
  }
  const std::string topics = "the camera_info of " + topic_[0] + " ... " + topic_[streams_ - 1];
  // Stream 1 is Middle's (Top's), or a pair's Right, which stands for both.
  const RigLayout layout = settings_.pair ? RigLayout::kInline : settings_.layout;
  return rig_from_camera_info(*set.infos[0], *set.infos[1], *set.infos[streams_ - 1], topics,
                              layout);
}

// ~calib's rectifier; with ~raw the one of the set's camera_info, rebuilt where it changed.
const Rectifier* TrinocularNode::rectifier_for(const FrameSet& set) {
  if (!settings_.raw) return rectifier_.get();
  geometry(set);  // every camera_info received, an Error naming the missing one otherwise
  bool same = rectifier_ != nullptr;
  for (int s = 0; s < streams_; ++s) {
    const sensor_msgs::CameraInfo& a = *set.infos[s];
    const sensor_msgs::CameraInfo& b = info_rectified_[s];
    same = same && a.width == b.width && a.height == b.height && a.D == b.D && a.K == b.K &&
           a.R == b.R && a.P == b.P && a.distortion_model == b.distortion_model;
  }
  if (!same) {
    const int last = streams_ - 1;  // stream 1 is Middle's, or a pair's Right (both)
    rectifier_ =
        rectifier_from_camera_info(*set.infos[0], *set.infos[1], *set.infos[last],
                                   "the camera_info of " + topic_[0] + " ... " + topic_[last]);
    for (int s = 0; s < streams_; ++s) info_rectified_[s] = *set.infos[s];
  }
  return rectifier_.get();
}

std::string TrinocularNode::camera_name(int stream) const {
  const int camera = camera_[stream];
  return camera == 1 && settings_.layout == RigLayout::kLShaped ? "top" : kCameraNames[camera];
}

void TrinocularNode::process(const FrameSet& set) {
  const Rectifier* rectifier = rectifier_for(set);
  auto view = [&](int s) {
    cv::Mat v = view_from_message(*set.images[s], topic_[s]);
    if (!rectifier) return v;
    if (v.size() != rectifier->size()) {
      throw Error(fmt::format("{}: {}x{} images, but {} gives {}x{}", topic_[s], v.cols, v.rows,
                              geometry_source_, rectifier->size().width, rectifier->size().height));
    }
    return rectifier->rectify(v, camera_[s]);
  };
  std::vector<cv::Mat> views;
  std::vector<std::string> names;
  for (int s = 0; s < streams_; ++s) {
    views.push_back(view(s));
    names.push_back(topic_[s]);
  }
  Sample sample = positional_sample(fmt::format("{:.6f}", set.images[0]->header.stamp.toSec()),
                                    views, names, settings_.layout);
  const RigGeometry rig = geometry(set);
  DisparityMethod& method = *method_;
  const FramePrediction p =
      predict_frame(method, sample, &rig, geometry_source_, 0, settings_.min_confidence,
                    settings_.seed_range ? &seed_ : nullptr);
  const cv::Mat& disparity = p.disparity;
  const cv::Mat& confidence = p.confidence;

  const std_msgs::Header& header = set.images[0]->header;
  disparity_pub_.publish(disparity_message(disparity, rig, method.maxdisp(),
                                           method_info(method.kind()).resolution, header));
  if (depth_pub_.getNumSubscribers() > 0) {
    depth_pub_.publish(float_image_message(depth_with_nan(disparity, rig), header));
  }
  if (confidence_pub_.getNumSubscribers() > 0 && !confidence.empty()) {
    confidence_pub_.publish(float_image_message(confidence, header));
  }
  if (points_pub_.getNumSubscribers() > 0) {
    points_pub_.publish(
        point_cloud_message(disparity, sample.left, rig, settings_.max_depth, header));
  }
}

void TrinocularNode::publish_diagnostics(double frame_seconds, const std::string& error) {
  std::vector<int64_t> unmatched;
  {
    const std::lock_guard<std::mutex> lock(match_mutex_);
    unmatched = matcher_.discarded();
  }
  diagnostic_msgs::DiagnosticStatus status;
  status.name = "tristereo_node: " + ros::this_node::getName();
  status.hardware_id = topic_[0];
  status.level = error.empty() ? diagnostic_msgs::DiagnosticStatus::OK
                               : diagnostic_msgs::DiagnosticStatus::ERROR;
  status.message = error.empty() ? fmt::format("{:.3f} s a set", frame_seconds) : error;
  auto value = [&](const std::string& key, const std::string& v) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = v;
    status.values.push_back(kv);
  };
  value("frame_seconds", fmt::format("{:.4f}", frame_seconds));
  value("sets_published", std::to_string(frames_.load()));
  value("sets_failed", std::to_string(failed_.load()));
  value("sets_dropped_while_busy", std::to_string(dropped_busy_.load()));
  for (int s = 0; s < streams_; ++s) {
    value("frames_unmatched_" + std::string(kCameraNames[camera_[s]]),
          std::to_string(unmatched[s]));
  }
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  array.status.push_back(status);
  diagnostics_pub_.publish(array);
}

}  // namespace tristereo::ros_bridge
