#pragma once

// ROS 1 messages to and from what the tool's methods take and give: image messages to views,
// camera_info to the rig, and the disparity as the messages ROS's stereo consumers read
// (stereo_msgs/DisparityImage as stereo_image_proc publishes it, an organised PointCloud2 of
// x y z rgb, depth in metres as REP 118 asks). Shared by the node and the rosbag reader.

#include <memory>
#include <string>

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <stereo_msgs/DisparityImage.h>
#include <opencv2/core.hpp>

#include "calib/calibration.h"
#include "core/rig.h"

namespace tristereo::ros_bridge {

// The view the methods take (CV_32FC3 RGB in [0, 1]) from an image message of any encoding
// cv_bridge converts to RGB (mono, RGB, BGR with or without alpha, Bayer; 8 or 16 bit). Throws
// Error naming `topic` and the encoding otherwise.
cv::Mat view_from_message(const sensor_msgs::Image& image, const std::string& topic);

// The image a compressed image message (`.../compressed`, as compressed_image_transport writes
// it: JPEG or PNG, 8 or 16 bit) holds, decoded by the tool's own codecs (data/image_codec.h), its
// header kept. `format` says what the pixels were before compression ("bayer_rggb8; png
// compressed", "rgb8; jpeg compressed bgr8", or the older "jpeg"/"png"): a one-channel image of
// a Bayer encoding keeps it (view_from_message debayers), any other is mono, BGR or BGRA by its
// channels. Throws Error naming `topic`.
sensor_msgs::ImagePtr image_from_compressed(const sensor_msgs::CompressedImage& image,
                                            const std::string& topic);
// view_from_message of that image.
cv::Mat view_from_compressed(const sensor_msgs::CompressedImage& image, const std::string& topic);

// The rectified rig three camera_infos describe, as stereo_image_proc reads a pair's: Left's
// projection P gives the focal length and principal point, and each camera's P[3] = -f B its
// offset B (m) along the rig's line; baselines from Left's. For a stereo pair pass the Right's
// info as `middle` too. An L-shaped rig (`layout`) passes Top's info as `middle`: its P[7] = f B
// gives its height B (m) above Left. Throws Error naming the topic whose info does not fit:
// another focal length, no offset (an unrectified or mono camera_info), Right not beyond Middle,
// Top not above Left.
RigGeometry rig_from_camera_info(const sensor_msgs::CameraInfo& left,
                                 const sensor_msgs::CameraInfo& middle,
                                 const sensor_msgs::CameraInfo& right,
                                 const std::string& topics = "the camera_info topics",
                                 RigLayout layout = RigLayout::kInline);

// The layout a rig's second camera_info says: an L-shaped rig's Top where its projection has a
// vertical offset (P[7]) and no horizontal one (P[3]), else in line.
RigLayout layout_of_second_camera(const sensor_msgs::CameraInfo& second);

// Whether an image topic carries a camera's raw views (`.../image_raw`, or its `/compressed`),
// which the camera_info beside it (D, K, R, P) rectifies.
bool is_raw_image_topic(const std::string& topic);

// The rectification the raw cameras' camera_infos describe, as image_proc applies it: D and K of
// the raw camera (distortion_model plumb_bob or rational_polynomial; an empty D: none), R into
// the rectified frame (all zeros: the identity, as hand-written infos leave it), P the rectified
// projection. For a stereo pair pass the Right's info as `middle` too. Throws Error naming
// `topics` where an info is of another size or model, or makes no sense.
std::unique_ptr<Rectifier> rectifier_from_camera_info(const sensor_msgs::CameraInfo& left,
                                                      const sensor_msgs::CameraInfo& middle,
                                                      const sensor_msgs::CameraInfo& right,
                                                      const std::string& topics);

// The wide pair's disparity (CV_32FC1, px, 0 = unknown) as a DisparityImage: f and T of the
// wide pair, the range [0, maxdisp) searched, unknown pixels below min_disparity (-1), as
// consumers of stereo_image_proc's test them. `delta_d`: the method's resolution (px).
stereo_msgs::DisparityImage disparity_message(const cv::Mat& disparity, const RigGeometry& rig,
                                              double maxdisp, double delta_d,
                                              const std_msgs::Header& header);

// A CV_32FC1 map (depth in metres, a confidence) as a 32FC1 image message.
sensor_msgs::Image float_image_message(const cv::Mat& map, const std_msgs::Header& header);

// Depth (m) of the disparity, NaN where unknown (REP 118).
cv::Mat depth_with_nan(const cv::Mat& disparity, const RigGeometry& rig);

// The organised point cloud (one point per pixel, x y z in metres in the Left camera's frame and
// the Left view's colour as rgb); NaN where the disparity is unknown or the point lies beyond
// max_depth.
sensor_msgs::PointCloud2 point_cloud_message(const cv::Mat& disparity, const cv::Mat& left,
                                             const RigGeometry& rig, double max_depth,
                                             const std_msgs::Header& header);

}  // namespace tristereo::ros_bridge
