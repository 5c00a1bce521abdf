#include "model/spline_alignment.h"

#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "model/mac_counter.h"
#include "model/stage_scope.h"

namespace tristereo {

namespace {

// Second derivatives of the natural spline as a linear map of the knot values: rows 0 and n-1
// are zero (natural ends); inner rows solve M[i-1] + 4 M[i] + M[i+1] = 6 (y[i-1] - 2 y[i] + y[i+1])
// by the Thomas algorithm, one right-hand side per knot.
std::vector<std::vector<double>> second_derivative_map(int64_t n) {
  std::vector<std::vector<double>> s(n, std::vector<double>(n, 0.0));
  const int64_t inner = n - 2;
  if (inner <= 0) return s;
  // Forward elimination of the constant tridiagonal (1, 4, 1) is the same for every column.
  std::vector<double> c_prime(inner), denom(inner);
  for (int64_t i = 0; i < inner; ++i) {
    denom[i] = 4.0 - (i > 0 ? c_prime[i - 1] : 0.0);
    c_prime[i] = 1.0 / denom[i];
  }
  std::vector<double> rhs(inner), m(inner);
  for (int64_t k = 0; k < n; ++k) {
    for (int64_t i = 0; i < inner; ++i) {
      const int64_t knot = i + 1;  // equation for inner knot `knot`
      double r = 0.0;
      if (k == knot - 1 || k == knot + 1) r = 6.0;
      if (k == knot) r = -12.0;
      rhs[i] = (r - (i > 0 ? rhs[i - 1] : 0.0)) / denom[i];
    }
    for (int64_t i = inner - 1; i >= 0; --i) {
      m[i] = rhs[i] - (i + 1 < inner ? c_prime[i] * m[i + 1] : 0.0);
    }
    for (int64_t i = 0; i < inner; ++i) s[i + 1][k] = m[i];
  }
  return s;
}

}  // namespace

torch::Tensor natural_spline_matrix(int64_t knots, double ratio) {
  if (knots < 1) throw Error("natural_spline_matrix: need at least one knot");
  if (!(ratio >= 1.0) || !std::isfinite(ratio)) {
    throw Error("baseline ratio r = b_LR / b_LM must be finite and >= 1, got " +
                std::to_string(ratio));
  }
  torch::Tensor w = torch::zeros({knots, knots}, torch::kFloat64);
  auto a = w.accessor<double, 2>();
  if (knots == 1) {
    a[0][0] = 1.0;
    return w;
  }
  const auto s = second_derivative_map(knots);
  for (int64_t d = 0; d < knots; ++d) {
    const double x = static_cast<double>(d) / ratio;
    const int64_t i = std::min<int64_t>(static_cast<int64_t>(std::floor(x)), knots - 2);
    const double t = x - static_cast<double>(i), u = 1.0 - t;
    // S(x) = u y_i + t y_{i+1} + (u^3 - u) M_i / 6 + (t^3 - t) M_{i+1} / 6
    a[d][i] += u;
    a[d][i + 1] += t;
    const double ci = (u * u * u - u) / 6.0, cj = (t * t * t - t) / 6.0;
    for (int64_t k = 0; k < knots; ++k) a[d][k] += ci * s[i][k] + cj * s[i + 1][k];
  }
  return w;
}

torch::Tensor align_disparity_axis(const torch::Tensor& volume, const torch::Tensor& matrix,
                                   KernelPath path) {
  const int64_t d = volume.size(2);
  if (matrix.dim() != 2 || matrix.size(0) != d || matrix.size(1) != d) {
    throw Error("align_disparity_axis: matrix is not " + std::to_string(d) + " x " +
                std::to_string(d));
  }
  StageScope scope("alignment");
  MacCounter::record_other(volume.numel() * d);
  return path == KernelPath::kReference ? align_disparity_axis_reference(volume, matrix)
                                        : align_disparity_axis_fast(volume, matrix);
}

torch::Tensor align_disparity_axis_reference(const torch::Tensor& volume,
                                             const torch::Tensor& matrix) {
  const int64_t b = volume.size(0), g = volume.size(1), d = volume.size(2), h = volume.size(3),
                w = volume.size(4);
  return torch::matmul(matrix.to(volume.options()), volume.reshape({b * g, d, h * w}))
      .view({b, g, d, h, w});
}

torch::Tensor align_disparity_axis_fast(const torch::Tensor& volume, const torch::Tensor& matrix) {
  const int64_t b = volume.size(0), g = volume.size(1), d = volume.size(2), h = volume.size(3),
                w = volume.size(4);
  const torch::Tensor m = matrix.to(volume.options());
  // Channels-last-3d memory is, per batch, a D x (H*W*G) matrix: one product, no transposes.
  const torch::Tensor v = volume.contiguous(at::MemoryFormat::ChannelsLast3d)
                              .permute({0, 2, 3, 4, 1})
                              .reshape({b, d, h * w * g});
  // mm per batch: torch::matmul would fold the batch by transposing (copies of the volume).
  std::vector<torch::Tensor> per_batch;
  for (int64_t i = 0; i < b; ++i) per_batch.push_back(torch::mm(m, v[i]));
  const torch::Tensor out = b == 1 ? per_batch[0].unsqueeze(0) : torch::stack(per_batch);
  return out.view({b, d, h, w, g}).permute({0, 4, 1, 2, 3});
}

}  // namespace tristereo
