#pragma once

#include <vector>

#include <torch/torch.h>
#include <opencv2/core.hpp>

#include "data/sample.h"

namespace tristereo {

// Samples stacked as tensors: views B x 3 x H x W on [0, 1] (not normalised); disparity B x H x W
// and valid (bool) B x H x W, undefined when the samples have no ground truth; hints B x H x W
// (Sample::hints), undefined when the samples have none.
struct Batch {
  torch::Tensor left, middle, right;  // middle: an L-shaped rig's Top where l_shaped
  bool l_shaped = false;
  torch::Tensor disparity, valid;
  torch::Tensor hints;
  bool has_ground_truth() const { return disparity.defined(); }
};

// CV_32FC3 RGB H x W -> 3 x H x W float tensor (a copy).
torch::Tensor image_to_tensor(const cv::Mat& image);
// CV_32FC1 or CV_8UC1 H x W -> float32 or uint8 H x W tensor (a copy).
torch::Tensor map_to_tensor(const cv::Mat& map);
// H x W float tensor -> CV_32FC1 (a copy).
cv::Mat tensor_to_mat(const torch::Tensor& map);

// All samples must share one size and layout, and all or none have ground truth, and all or none
// hints.
Batch make_batch(const std::vector<Sample>& samples);

}  // namespace tristereo
