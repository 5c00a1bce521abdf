#pragma once

#include <random>
#include <string>

#include <opencv2/core.hpp>

#include "classical/multi_view.h"
#include "core/rig.h"
#include "data/disparity_io.h"

namespace tristereo {

// The baseline ratio r = b_LR / b_LM a sample runs at: 1 for a stereo pair (its one baseline
// serves as both, the identity alignment), else the rig's. The one place this is decided.
inline double run_ratio(bool binocular, double rig_ratio) { return binocular ? 1.0 : rig_ratio; }

// The rig ratio of a sample that names none: the bundled weights' rig (b_LR = 2 b_LM).
inline constexpr double kDefaultRigRatio = 2.0;

// One trinocular sample: views CV_32FC3 RGB in [0, 1] of one size, Left the reference, and the
// Left view's disparity on the wide (LR) scale when ground truth exists.
struct Sample {
  std::string id;
  cv::Mat left, middle, right;
  DisparityMap disparity;  // empty without ground truth
  // Sparse disparities that guide the network (guide_volume): CV_32FC1 on the Left view, wide
  // scale, 0 = no hint; empty: none given (a LiDAR projected into the Left view, a file).
  cv::Mat hints;
  // A stereo pair (KITTI): `middle` holds the right image, the binocular deployment.
  bool binocular = false;
  // An L-shaped rig's Top view (above Left, its baseline b_LR / ratio); `middle` is empty then.
  cv::Mat top;
  // A rig of K views (infer --views, RigGeometry::views): each view beside Left on its axis at its
  // share of the disparity, matched by tri-sgm's multi-view rule; middle, top and right empty.
  std::vector<MatchedView> views;
  // The rig's geometry and the call's search travel with the sample, so that one method object
  // serves samples of any rig and any stream at once. rig_ratio: b_LR / b_LM in line, b_LR / b_LT
  // for an L-shaped rig (0: not given, see rig_ratio_or). search_limit: the largest wide-scale
  // disparity worth searching (a stream's next frame, StreamRangeSeed; 0: the method's range).
  double rig_ratio = 0;
  int search_limit = 0;

  // The sample as a stereo pair, the binocular deployment: Right stands in for Middle (also to
  // keep a pair one after its Right view changed); an L-shaped rig's Top is dropped.
  void make_pair() {
    middle = right;
    top = cv::Mat();
    binocular = true;
  }
  // The rig's ratio, or `fallback` where the sample names none (a network's trained ratio).
  double rig_ratio_or(double fallback) const { return rig_ratio > 0 ? rig_ratio : fallback; }
  // The ratio the sample runs at: 1 for a stereo pair, else rig_ratio_or(fallback).
  double ratio(double fallback) const { return run_ratio(binocular, rig_ratio_or(fallback)); }
  // The narrow pair's second view, empty for a stereo pair (the classical matchers' input).
  cv::Mat narrow_view() const { return binocular ? cv::Mat() : middle; }
  bool has_ground_truth() const { return !disparity.empty(); }
  bool l_shaped() const { return !top.empty(); }
  bool multi_view() const { return !views.empty(); }
  cv::Size size() const { return left.size(); }

  // The same window of every view and of the ground truth.
  Sample crop(const cv::Rect& window) const;
};

// A rig's views given by position (a video per camera, a bag's or the node's topics): Left, the
// second view (Middle in line, Top on an L-shaped rig; none for a stereo pair), Right. Each is
// checked against Left's size, an Error naming both by `names` otherwise.
Sample positional_sample(std::string id, const std::vector<cv::Mat>& views,
                         const std::vector<std::string>& names, RigLayout layout);

// A uniformly random window of height x width (the whole image when it is smaller).
cv::Rect random_window(cv::Size image, int height, int width, std::mt19937_64& rng);

// The bottom-right window (CARLA test crops), clipped to the image.
cv::Rect bottom_right_window(cv::Size image, int height, int width);

}  // namespace tristereo
