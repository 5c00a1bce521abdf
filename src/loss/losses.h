#pragma once

// Training losses of docs/design.md §3. Disparities are B x H x W on the wide scale; images
// B x 3 x H x W on [0, 1].

#include <torch/torch.h>

namespace tristereo {

// Huber loss (0.5 e^2 below delta, delta (|e| - delta / 2) above), mean over `valid` pixels;
// delta = 1 is smooth-L1. Zero (with gradient) when no pixel is valid.
torch::Tensor huber_loss(const torch::Tensor& pred, const torch::Tensor& target,
                         const torch::Tensor& valid, double delta = 0.25);

// Samples `image` at (x - scale * disparity, y), bilinearly, zeros outside: the Left view
// reconstructed from another view. Also returns where the sample fell inside the image.
torch::Tensor warp_by_disparity(const torch::Tensor& image, const torch::Tensor& disparity,
                                double scale, torch::Tensor* inside = nullptr);

// The same along columns: `image` sampled at (x, y - scale * disparity), the Left view
// reconstructed from a view above (scale < 0: an L-shaped rig's Top) or below it.
torch::Tensor warp_by_vertical_disparity(const torch::Tensor& image, const torch::Tensor& disparity,
                                         double scale, torch::Tensor* inside = nullptr);

// SSIM over 3 x 3 blocks (mean and variances by 3 x 3 average pooling, reflection padded,
// C1 = 0.01^2, C2 = 0.03^2), per pixel and channel.
torch::Tensor ssim_3x3(const torch::Tensor& x, const torch::Tensor& y);

// alpha (1 - SSIM) / 2 + (1 - alpha) |I - I_hat|, mean over channels and the `mask` pixels
// (B x H x W, float or bool).
torch::Tensor photometric_loss(const torch::Tensor& image, const torch::Tensor& reconstruction,
                               const torch::Tensor& mask, double alpha = 0.85);

// Edge-aware smoothness: |dx d| exp(-|dx I|) + |dy d| exp(-|dy I|), image gradients averaged over
// channels; the mean of each term over its pixels.
torch::Tensor smoothness_loss(const torch::Tensor& disparity, const torch::Tensor& image);

}  // namespace tristereo
