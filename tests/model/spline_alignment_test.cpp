#include "model/spline_alignment.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

// Independent truth: solve the natural-spline system densely (torch::linalg_solve) for the
// second derivatives, then evaluate the piecewise cubic directly.
std::vector<double> dense_spline_eval(const std::vector<double>& y, double ratio) {
  const int64_t n = static_cast<int64_t>(y.size());
  torch::Tensor a = torch::zeros({n, n}, torch::kFloat64);
  torch::Tensor rhs = torch::zeros({n}, torch::kFloat64);
  a[0][0] = 1.0;
  a[n - 1][n - 1] = 1.0;
  for (int64_t i = 1; i + 1 < n; ++i) {
    a[i][i - 1] = 1.0;
    a[i][i] = 4.0;
    a[i][i + 1] = 1.0;
    rhs[i] = 6.0 * (y[i - 1] - 2.0 * y[i] + y[i + 1]);
  }
  torch::Tensor m = torch::linalg_solve(a, rhs);
  std::vector<double> out(n);
  for (int64_t d = 0; d < n; ++d) {
    const double x = d / ratio;
    int64_t i = static_cast<int64_t>(x);
    if (i > n - 2) i = n - 2;
    const double t = x - i, u = 1 - t;
    out[d] = u * y[i] + t * y[i + 1] + (u * u * u - u) * m[i].item<double>() / 6 +
             (t * t * t - t) * m[i + 1].item<double>() / 6;
  }
  return out;
}

TEST(SplineAlignment, MatchesReferenceMatrixForRatio2) {
  std::ifstream in(testing::source_path("data/spec/spline_r2_D48.txt"));
  ASSERT_TRUE(in) << "missing ../shared/spec/spline_r2_D48.txt";
  const torch::Tensor w = natural_spline_matrix(48, 2.0);
  std::string line;
  int64_t row = 0;
  double worst = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double v;
    for (int64_t k = 0; k < 48; ++k) {
      ASSERT_TRUE(s >> v) << "row " << row;
      worst = std::max(worst, std::abs(v - w[row][k].item<double>()));
    }
    ++row;
  }
  EXPECT_EQ(row, 48);
  EXPECT_LT(worst, 1e-12);
}

TEST(SplineAlignment, MatchesDenseSolveForSeveralRatios) {
  torch::manual_seed(3);
  for (double ratio : {1.0, 1.5, 2.0, 2.7, 3.0, 4.0}) {
    for (int64_t n : {2, 3, 5, 12, 48}) {
      torch::Tensor y = torch::randn({n}, torch::kFloat64);
      std::vector<double> yv(y.data_ptr<double>(), y.data_ptr<double>() + n);
      const auto expected = dense_spline_eval(yv, ratio);
      const torch::Tensor got = torch::matmul(natural_spline_matrix(n, ratio), y);
      for (int64_t d = 0; d < n; ++d) {
        EXPECT_NEAR(got[d].item<double>(), expected[d], 1e-10) << "r=" << ratio << " n=" << n;
      }
    }
  }
}

TEST(SplineAlignment, RatioOneIsIdentity) {
  EXPECT_TRUE(
      torch::allclose(natural_spline_matrix(48, 1.0), torch::eye(48, torch::kFloat64), 0, 1e-13));
}

TEST(SplineAlignment, ReproducesKnotsAndLinearDataExactly) {
  const double ratio = 2.0;
  const torch::Tensor w = natural_spline_matrix(48, ratio);
  // Even wide levels fall on narrow knots: aligned[2k] = narrow[k].
  torch::Tensor y = torch::randn({48}, torch::kFloat64);
  torch::Tensor aligned = torch::matmul(w, y);
  for (int64_t k = 0; k < 24; ++k) {
    EXPECT_NEAR(aligned[2 * k].item<double>(), y[k].item<double>(), 1e-12);
  }
  // A line is its own natural spline: aligned[d] = a + b d / r.
  torch::Tensor x = torch::arange(48, torch::kFloat64);
  torch::Tensor line = 3.0 - 0.25 * x;
  EXPECT_TRUE(torch::allclose(torch::matmul(w, line), 3.0 - 0.25 * x / ratio, 0, 1e-11));
  // Rows sum to one (constants are preserved).
  EXPECT_TRUE(torch::allclose(w.sum(1), torch::ones({48}, torch::kFloat64), 0, 1e-12));
}

TEST(SplineAlignment, RejectsRatioBelowOne) {
  EXPECT_THROW(natural_spline_matrix(48, 0.5), Error);
  EXPECT_THROW(natural_spline_matrix(48, std::nan("")), Error);
}

class SplineAlignmentOnPath : public ::testing::TestWithParam<KernelPath> {};

TEST_P(SplineAlignmentOnPath, AppliesAlongDisparityAxis) {
  torch::manual_seed(5);
  torch::Tensor v = torch::randn({2, 3, 8, 4, 5});
  torch::Tensor w = natural_spline_matrix(8, 2.0);
  torch::Tensor out = align_disparity_axis(v, w, GetParam());
  ASSERT_EQ(out.sizes(), v.sizes());
  // Naive loop over every cell.
  auto wa = w.to(torch::kFloat32);
  for (int64_t b : {0, 1})
    for (int64_t h : {0, 3})
      for (int64_t x : {0, 4}) {
        for (int64_t d = 0; d < 8; ++d) {
          float expected = 0;
          for (int64_t k = 0; k < 8; ++k)
            expected += wa[d][k].item<float>() * v[b][2][k][h][x].item<float>();
          EXPECT_NEAR(out[b][2][d][h][x].item<float>(), expected, 1e-5);
        }
      }
  EXPECT_THROW(align_disparity_axis(v, natural_spline_matrix(7, 2.0), GetParam()), Error);
}

INSTANTIATE_TEST_SUITE_P(BothHalves, SplineAlignmentOnPath,
                         ::testing::Values(KernelPath::kReference, KernelPath::kFast),
                         [](const auto& info) {
                           return std::string(kernel_path_name(info.param));
                         });

}  // namespace
}  // namespace tristereo
