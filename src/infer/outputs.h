#pragma once

// What `tristereo infer` writes: disparity (PFM float, KITTI PNG, colourised), and with a rig
// description depth (PFM, metres) and a coloured point cloud (PLY).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/rig.h"
#include "data/disparity_io.h"

namespace tristereo {

// Depth in metres from wide-scale disparity: f b_LR / d; invalid (d <= 0) as 0.
cv::Mat depth_from_disparity(const cv::Mat& disparity, const RigGeometry& rig);

// Binary little-endian PLY: float x y z (metres, Left camera frame: x right, y down, z forward)
// and uchar red green blue from the Left image (CV_32FC3 RGB [0, 1]); points with depth 0 or
// beyond max_depth are left out. Returns the number of points written.
int64_t write_point_cloud_ply(const std::string& path, const cv::Mat& disparity,
                              const cv::Mat& left, const RigGeometry& rig, double max_depth);

struct OutputOptions {
  bool pfm = true, png = true, color = true, depth = true, ply = true;
  double max_depth = 100.0;  // metres, for the point cloud
  double color_max = 0.0;    // disparity at the top of the colour map; 0: the image's maximum
};

// `dir` made where it is not (with its parents), and checked to be a folder this process may
// write into; throws Error naming it otherwise.
void make_output_folder(const std::string& dir);

// Writes the outputs of one prediction into `dir` (created): disparity.pfm, disparity.png,
// disparity_color.png, with a rig depth.pfm and points.ply, and with a `confidence` map
// confidence.pfm (with the PFMs). Returns the files written.
std::vector<std::string> write_prediction(const std::string& dir, const cv::Mat& left,
                                          const cv::Mat& disparity, const RigGeometry* rig,
                                          const OutputOptions& options,
                                          const cv::Mat& confidence = cv::Mat());

// The files a prediction may leave in its folder: write_prediction's, confidence.pfm, error.png.
// Those of them that `written` does not hold are removed from `dir`, so that a run into the
// folder of an earlier one leaves none of that run's outputs beside its own (other files are
// left alone). Returns the files removed.
std::vector<std::string> remove_stale_outputs(const std::string& dir,
                                              const std::vector<std::string>& written);

}  // namespace tristereo
