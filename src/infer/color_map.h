#pragma once

#include <opencv2/core.hpp>

#include "data/disparity_io.h"

namespace tristereo {

// Colours a disparity map with the perceptual Turbo map over [0, max_disparity] (near = red,
// far = blue); invalid pixels black. max_disparity <= 0: the valid maximum. Returns CV_8UC3 RGB.
cv::Mat colorize_disparity(const DisparityMap& disparity, double max_disparity = 0);

// The same with a legend strip below: the colour ramp with its disparity range in pixels.
cv::Mat colorize_disparity_with_legend(const DisparityMap& disparity, double max_disparity = 0);

// KITTI-style error map: the error relative to the 3 px / 5 % rule in ten log-spaced colour bins
// (blue: well within, red: far outside); pixels without ground truth black. CV_8UC3 RGB.
cv::Mat error_map(const cv::Mat& prediction, const DisparityMap& ground_truth);

}  // namespace tristereo
