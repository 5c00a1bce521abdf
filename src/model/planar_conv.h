#pragma once

// 3D convolutions of GwcNet's shapes run as 2D convolutions over the planes of a channels-last-3d
// volume (volume_planes.h): the depth taps are stacked on channels, so oneDNN's 2D kernels do the
// work. Each takes the PyTorch weight of the 3D layer (so gradients reach the real parameters), an
// optional bias (batch norm folded in at inference) and returns a channels-last-3d volume equal to
// torch's conv3d / conv_transpose3d up to float rounding.

#include <torch/torch.h>

namespace tristereo {

// Conv3d, kernel 3, padding 1, stride 1 or 2 in all axes, groups 1. weight: Cout x Cin x 3x3x3.
torch::Tensor planar_conv3d(const torch::Tensor& volume, const torch::Tensor& weight,
                            const torch::Tensor& bias, int64_t stride);

// Conv3d, kernel 1 (GwcNet's hourglass redirections). weight: Cout x Cin x 1x1x1.
torch::Tensor planar_pointwise_conv3d(const torch::Tensor& volume, const torch::Tensor& weight,
                                      const torch::Tensor& bias);

// Depthwise Conv3d, kernel 3, padding 1, groups = channels (guided addition). weight: C x 1 x
// 3x3x3.
torch::Tensor planar_depthwise_conv3d(const torch::Tensor& volume, const torch::Tensor& weight,
                                      const torch::Tensor& bias);

// ConvTranspose3d(kernel 3, stride 2, padding 1, output_padding 1), doubling D, H and W, as one
// 2x2 sub-pixel convolution over depth pairs (d, d+1) whose 8 output phases are interleaved.
// weight: Cin x Cout x 3x3x3.
torch::Tensor planar_conv_transpose3d(const torch::Tensor& volume, const torch::Tensor& weight,
                                      const torch::Tensor& bias);

}  // namespace tristereo
