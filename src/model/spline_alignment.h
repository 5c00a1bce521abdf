#pragma once

#include <torch/torch.h>

#include "model/kernel_path.h"

namespace tristereo {

// The natural cubic spline through `knots` unit-spaced values, evaluated at d / ratio for
// d = 0..knots-1, as a knots x knots matrix W (float64): aligned[d] = sum_k W[d][k] * y[k].
// The spline is linear in the knot values, so this matrix is the whole alignment of the narrow
// cost volume onto the wide volume's disparity levels. Requires ratio >= 1.
torch::Tensor natural_spline_matrix(int64_t knots, double ratio);

// Applies `matrix` (D x D) along the disparity axis (dim 2) of a B x G x D x H x W volume: the
// dispatch point of a batched matmul (reference) and one product per batch on the volume's
// channels-last-3d memory, no transposes (fast).
torch::Tensor align_disparity_axis(const torch::Tensor& volume, const torch::Tensor& matrix,
                                   KernelPath path);
torch::Tensor align_disparity_axis_reference(const torch::Tensor& volume,
                                             const torch::Tensor& matrix);
torch::Tensor align_disparity_axis_fast(const torch::Tensor& volume, const torch::Tensor& matrix);

}  // namespace tristereo
