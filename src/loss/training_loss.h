#pragma once

#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/rig.h"

namespace tristereo {

// Which reconstructions the photometric loss uses: warp(I_R, d) and/or warp(I_M, d / r).
enum class PhotometricViews { kRight, kMiddle, kBoth };
PhotometricViews parse_photometric_views(const std::string& name);  // right | middle | both

// lambda_d L_d + lambda_p L_p + lambda_s L_s, per network output, weighted by
// `output_weights` (deep supervision: {classif0, classif1}).
struct LossConfig {
  double lambda_d = 1.0;
  double lambda_p = 0.0;
  double lambda_s = 0.0;
  double huber_delta = 0.25;
  double alpha = 0.85;
  PhotometricViews views = PhotometricViews::kRight;
  std::vector<double> output_weights = {0.5, 1.0};
  double maxdisp = 192;  // ground truth counts where 0 < d < maxdisp
  double ratio = 2.0;
};

struct LossTerms {
  torch::Tensor total;
  double disparity = 0, photometric = 0, smoothness = 0;  // of the final output, for logs
  int64_t supervised_pixels = 0;  // ground-truth pixels the disparity term saw (0 < d < maxdisp)
};

// images: [0, 1] B x 3 x H x W; disparity/valid undefined when lambda_d = 0. `middle` holds an
// L-shaped rig's Top view (`layout` kLShaped), whose photometric warp runs along columns.
LossTerms training_loss(const std::vector<torch::Tensor>& outputs, const torch::Tensor& left,
                        const torch::Tensor& middle, const torch::Tensor& right,
                        const torch::Tensor& disparity, const torch::Tensor& valid,
                        const LossConfig& config, RigLayout layout = RigLayout::kInline);

}  // namespace tristereo
