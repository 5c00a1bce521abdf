#include "ros/ros_messages.h"

#include <cv_bridge/cv_bridge.h>
#include <fmt/format.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/image_limits.h"
#include "data/image_codec.h"
#include "infer/outputs.h"

namespace tristereo::ros_bridge {

namespace enc = sensor_msgs::image_encodings;

namespace {

bool sixteen_bit(const std::string& encoding) {
  try {
    return enc::bitDepth(encoding) == 16;
  } catch (const std::exception&) {
    return false;  // an encoding cv_bridge does not know: its conversion below names it
  }
}

}  // namespace

cv::Mat view_from_message(const sensor_msgs::Image& image, const std::string& topic) {
  const bool sixteen = sixteen_bit(image.encoding);
  cv_bridge::CvImagePtr rgb;
  try {
    rgb = cv_bridge::toCvCopy(image, sixteen ? enc::RGB16 : enc::RGB8);
  } catch (const std::exception& e) {
    throw Error(fmt::format(
        "{}: an image of encoding '{}' ({}x{}) cannot be read as RGB: {} (expected mono8/16, "
        "rgb8/16, bgr8/16, with or without alpha, or Bayer)",
        topic, image.encoding, image.width, image.height, e.what()));
  }
  cv::Mat view;
  rgb->image.convertTo(view, CV_32FC3, sixteen ? 1.0 / 65535.0 : 1.0 / 255.0);
  return view;
}

sensor_msgs::ImagePtr image_from_compressed(const sensor_msgs::CompressedImage& image,
                                            const std::string& topic) {
  const cv::Mat pixels = decode_image(image.data, topic + ": a compressed image");
  // What the pixels were before compression: the text before "; " in `format`.
  const size_t semicolon = image.format.find(';');
  const std::string before =
      semicolon == std::string::npos ? "" : image.format.substr(0, semicolon);
  const bool deep = pixels.depth() == CV_16U;
  std::string encoding;
  if (pixels.channels() == 1) {
    encoding = enc::isBayer(before) ? before : deep ? enc::MONO16 : enc::MONO8;
  } else {  // the codecs give OpenCV's channel order
    encoding = pixels.channels() == 4 ? (deep ? enc::BGRA16 : enc::BGRA8)
                                      : (deep ? enc::BGR16 : enc::BGR8);
  }
  return cv_bridge::CvImage(image.header, encoding, pixels).toImageMsg();
}

cv::Mat view_from_compressed(const sensor_msgs::CompressedImage& image, const std::string& topic) {
  return view_from_message(*image_from_compressed(image, topic), topic);
}

namespace {

// The offset (m) along the rig's line of the camera `info` describes: P = [f 0 cx -f B; ...].
double line_offset(const sensor_msgs::CameraInfo& info) { return -info.P[3] / info.P[0]; }
// The height (m) above the rectified frame's origin: P = [...; 0 f cy f B; ...] (ROS's P[7] =
// -fy Ty for a camera at y = Ty, y pointing down).
double height_offset(const sensor_msgs::CameraInfo& info) { return info.P[7] / info.P[5]; }

}  // namespace

RigLayout layout_of_second_camera(const sensor_msgs::CameraInfo& second) {
  return second.P[3] == 0 && second.P[7] != 0 ? RigLayout::kLShaped : RigLayout::kInline;
}

RigGeometry rig_from_camera_info(const sensor_msgs::CameraInfo& left,
                                 const sensor_msgs::CameraInfo& middle,
                                 const sensor_msgs::CameraInfo& right, const std::string& topics,
                                 RigLayout layout) {
  const sensor_msgs::CameraInfo* infos[3] = {&left, &middle, &right};
  for (const sensor_msgs::CameraInfo* info : infos) {
    if (!(info->P[0] > 0) || !std::isfinite(info->P[0])) {
      throw Error(fmt::format(
          "{}: a camera_info without a projection (P[0] = {}): the node needs rectified views' "
          "camera_info (P), or a rig (~rig) or calibration (~calib)",
          topics, info->P[0]));
    }
    if (std::abs(info->P[0] - left.P[0]) > 1e-6 * left.P[0]) {
      throw Error(fmt::format(
          "{}: the rectified cameras' focal lengths differ ({} and {} px): not one rectified "
          "rig",
          topics, left.P[0], info->P[0]));
    }
  }
  RigGeometry rig;
  rig.focal_px = left.P[0];
  rig.cx = left.P[2];
  rig.cy = left.P[6];
  rig.width = static_cast<int>(left.width);
  rig.height = static_cast<int>(left.height);
  rig.baseline_lr = line_offset(right) - line_offset(left);
  if (layout == RigLayout::kLShaped) {
    rig.layout = layout;
    rig.baseline_lt = height_offset(middle) - height_offset(left);
    if (!(rig.baseline_lt > 0) || !(rig.baseline_lr > 0)) {
      throw Error(fmt::format(
          "{}: the baselines from the projections are {} m (Top, from P[7]) and {} m (Right, "
          "from P[3]); each must be positive (P[7] = f B for Top above Left, P[3] = -f B for "
          "Right to its right)",
          topics, rig.baseline_lt, rig.baseline_lr));
    }
    rig.validate(topics);
    return rig;
  }
  rig.baseline_lm = line_offset(middle) - line_offset(left);
  if (!(rig.baseline_lm > 0) || !(rig.baseline_lr > 0)) {
    throw Error(fmt::format(
        "{}: the baselines from the projections' P[3] are {} m (Middle) and {} m (Right); each "
        "must be positive (P[3] = -f B, Right and Middle to the right of Left)",
        topics, rig.baseline_lm, rig.baseline_lr));
  }
  rig.validate(topics);
  return rig;
}

bool is_raw_image_topic(const std::string& topic) {
  for (const std::string end : {"/image_raw", "/image_raw/compressed"}) {
    if (topic.size() >= end.size() &&
        topic.compare(topic.size() - end.size(), end.size(), end) == 0)
      return true;
  }
  return topic == "image_raw" || topic == "image_raw/compressed";
}

std::unique_ptr<Rectifier> rectifier_from_camera_info(const sensor_msgs::CameraInfo& left,
                                                      const sensor_msgs::CameraInfo& middle,
                                                      const sensor_msgs::CameraInfo& right,
                                                      const std::string& topics) {
  const sensor_msgs::CameraInfo* infos[3] = {&left, &middle, &right};
  ViewRectification views[3];
  for (int v = 0; v < 3; ++v) {
    const sensor_msgs::CameraInfo& info = *infos[v];
    if (info.width != left.width || info.height != left.height) {
      throw Error(
          fmt::format("{}: camera_info of {}x{} and {}x{} images: one rig's cameras "
                      "share a size",
                      topics, left.width, left.height, info.width, info.height));
    }
    if (!info.D.empty() && info.distortion_model != "plumb_bob" &&
        info.distortion_model != "rational_polynomial") {
      throw Error(
          fmt::format("{}: distortion_model '{}'; the node rectifies plumb_bob and "
                      "rational_polynomial cameras",
                      topics, info.distortion_model));
    }
    views[v].K = cv::Mat(3, 3, CV_64F, const_cast<double*>(info.K.data())).clone();
    views[v].R = cv::Mat(3, 3, CV_64F, const_cast<double*>(info.R.data())).clone();
    if (cv::countNonZero(views[v].R) == 0) views[v].R = cv::Mat::eye(3, 3, CV_64F);
    views[v].P = cv::Mat(3, 4, CV_64F, const_cast<double*>(info.P.data())).clone();
    if (!info.D.empty()) views[v].D = cv::Mat(info.D, true).reshape(1, 1);
  }
  const int width = static_cast<int>(std::min<uint32_t>(left.width, kMaxImageSide + 1));
  const int height = static_cast<int>(std::min<uint32_t>(left.height, kMaxImageSide + 1));
  return std::make_unique<Rectifier>(cv::Size(width, height), views,
                                     topics + ": the raw cameras' camera_info");
}

stereo_msgs::DisparityImage disparity_message(const cv::Mat& disparity, const RigGeometry& rig,
                                              double maxdisp, double delta_d,
                                              const std_msgs::Header& header) {
  stereo_msgs::DisparityImage m;
  m.header = header;
  m.f = static_cast<float>(rig.focal_px);
  m.T = static_cast<float>(rig.baseline_lr);
  m.min_disparity = 0;
  m.max_disparity = static_cast<float>(maxdisp);
  m.delta_d = static_cast<float>(delta_d);
  m.valid_window.x_offset = 0;
  m.valid_window.y_offset = 0;
  m.valid_window.width = static_cast<uint32_t>(disparity.cols);
  m.valid_window.height = static_cast<uint32_t>(disparity.rows);
  cv::Mat published = disparity.clone();
  published.setTo(m.min_disparity - 1, disparity <= 0);
  m.image = float_image_message(published, header);
  return m;
}

sensor_msgs::Image float_image_message(const cv::Mat& map, const std_msgs::Header& header) {
  if (map.type() != CV_32FC1) throw Error("float_image_message: a CV_32FC1 map expected");
  sensor_msgs::Image image;
  cv_bridge::CvImage(header, enc::TYPE_32FC1, map).toImageMsg(image);
  return image;
}

cv::Mat depth_with_nan(const cv::Mat& disparity, const RigGeometry& rig) {
  cv::Mat depth = depth_from_disparity(disparity, rig);
  depth.setTo(std::numeric_limits<float>::quiet_NaN(), disparity <= 0);
  return depth;
}

sensor_msgs::PointCloud2 point_cloud_message(const cv::Mat& disparity, const cv::Mat& left,
                                             const RigGeometry& rig, double max_depth,
                                             const std_msgs::Header& header) {
  if (left.size() != disparity.size() || left.type() != CV_32FC3) {
    throw Error("point_cloud_message: the Left view (CV_32FC3) at the disparity's size expected");
  }
  sensor_msgs::PointCloud2 cloud;
  cloud.header = header;
  cloud.height = static_cast<uint32_t>(disparity.rows);
  cloud.width = static_cast<uint32_t>(disparity.cols);
  cloud.is_dense = false;  // unknown pixels are NaN points
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2FieldsByString(2, "xyz", "rgb");
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  sensor_msgs::PointCloud2Iterator<uint8_t> r(cloud, "r"), g(cloud, "g"), b(cloud, "b");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < disparity.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    const cv::Vec3f* c = left.ptr<cv::Vec3f>(v);
    for (int u = 0; u < disparity.cols; ++u, ++x, ++y, ++z, ++r, ++g, ++b) {
      const RigGeometry::Point p = rig.point(u, v, d[u]);
      const bool kept = p.z > 0 && p.z <= max_depth;
      *x = kept ? static_cast<float>(p.x) : nan;
      *y = kept ? static_cast<float>(p.y) : nan;
      *z = kept ? static_cast<float>(p.z) : nan;
      *r = cv::saturate_cast<uint8_t>(c[u][0] * 255.0f + 0.5f);
      *g = cv::saturate_cast<uint8_t>(c[u][1] * 255.0f + 0.5f);
      *b = cv::saturate_cast<uint8_t>(c[u][2] * 255.0f + 0.5f);
    }
  }
  return cloud;
}

}  // namespace tristereo::ros_bridge
