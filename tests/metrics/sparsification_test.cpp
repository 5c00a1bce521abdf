#include "metrics/sparsification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/error.h"

namespace tristereo {
namespace {

// The mean error of the k pixels a ranking puts first, straight from the definition.
double naive_top_mean(std::vector<std::pair<float, float>> key_error, double fraction) {
  std::stable_sort(key_error.begin(), key_error.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  const size_t k = std::max<size_t>(1, static_cast<size_t>(fraction * key_error.size() + 0.5));
  double sum = 0;
  for (size_t i = 0; i < k; ++i) sum += key_error[i].second;
  return sum / static_cast<double>(k);
}

TEST(Sparsification, CurveAndOracleAreTheMeansOfTheTopRankedPixels) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> errors(1000), confidences(1000);
  for (size_t i = 0; i < errors.size(); ++i) {
    errors[i] = 5 * u(rng);
    confidences[i] = u(rng);
  }
  const SparsificationCurve c = sparsification_curve(errors, confidences, 10);
  ASSERT_EQ(c.fractions.size(), 10u);
  std::vector<std::pair<float, float>> by_confidence, by_error;
  for (size_t i = 0; i < errors.size(); ++i) {
    by_confidence.emplace_back(-confidences[i], errors[i]);
    by_error.emplace_back(errors[i], errors[i]);
  }
  double area = 0;
  for (size_t s = 0; s < c.fractions.size(); ++s) {
    EXPECT_NEAR(c.epe[s], naive_top_mean(by_confidence, c.fractions[s]), 1e-9);
    EXPECT_NEAR(c.oracle[s], naive_top_mean(by_error, c.fractions[s]), 1e-9);
    EXPECT_LE(c.oracle[s], c.epe[s] + 1e-9);  // nothing ranks better than the errors themselves
    area += c.epe[s] / 10;
  }
  EXPECT_NEAR(c.area, area, 1e-9);
  EXPECT_NEAR(c.epe.back(), c.oracle.back(), 1e-9);  // all pixels kept: the plain mean
}

TEST(Sparsification, AConfidenceThatRanksTheErrorsIsTheOracle) {
  const std::vector<float> errors = {4, 1, 3, 0.5f, 2};
  const std::vector<float> perfect = {0.1f, 0.8f, 0.3f, 0.9f, 0.5f};
  const SparsificationCurve c = sparsification_curve(errors, perfect, 5);
  for (size_t s = 0; s < 5; ++s) EXPECT_DOUBLE_EQ(c.epe[s], c.oracle[s]);
  EXPECT_DOUBLE_EQ(c.epe[0], 0.5);
  const SparsificationCurve m = SparsificationCurve::mean({c, c});
  EXPECT_DOUBLE_EQ(m.area, c.area);
  EXPECT_THROW(sparsification_curve({1, 2}, {1}), Error);
}

}  // namespace
}  // namespace tristereo
