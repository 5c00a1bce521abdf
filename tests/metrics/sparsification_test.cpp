#include "metrics/sparsification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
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

TEST(PooledSparsification, EqualsTheCurveOfAllPixelsSortedWhereNoTwoShareALevel) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  // Distinct confidence levels (1 - c 0.2 % apart, the pool's levels 0.05 %), down to 1 - 1e-3.
  std::vector<float> levels(3000);
  for (size_t k = 0; k < levels.size(); ++k) levels[k] = 1.0f - 0.5f * std::pow(0.998f, k);
  std::shuffle(levels.begin(), levels.end(), rng);
  PooledSparsification pool;
  std::vector<float> all_errors, all_confidences;
  size_t next = 0;
  for (int image = 0; image < 3; ++image) {
    std::vector<float> errors(1000), confidences(1000);
    for (size_t i = 0; i < errors.size(); ++i) {
      errors[i] = 8 * u(rng) * u(rng);
      confidences[i] = levels[next++];
    }
    pool.add(errors, confidences);
    all_errors.insert(all_errors.end(), errors.begin(), errors.end());
    all_confidences.insert(all_confidences.end(), confidences.begin(), confidences.end());
  }
  EXPECT_EQ(pool.pixels(), 3000);
  const SparsificationCurve pooled = pool.curve(10);
  const SparsificationCurve sorted = sparsification_curve(all_errors, all_confidences, 10);
  ASSERT_EQ(pooled.fractions, sorted.fractions);
  for (size_t s = 0; s < sorted.fractions.size(); ++s) {
    EXPECT_NEAR(pooled.epe[s], sorted.epe[s], 1e-6);
    EXPECT_NEAR(pooled.oracle[s], sorted.oracle[s], 1.0 / 256);  // errors in 1/256 px levels
  }
  EXPECT_NEAR(pooled.area, sorted.area, 1e-6);
}

TEST(PooledSparsification, RanksThePixelsOfAllImagesAsOne) {
  // A sure, right image and an unsure, wrong one: pooled, the most confident half is the first
  // image's (error 0.5); image by image, each keeps half of its own pixels (mean 5.25).
  const std::vector<float> right_errors(100, 0.5f), right_confidences(100, 0.9f);
  const std::vector<float> wrong_errors(100, 10.0f), wrong_confidences(100, 0.2f);
  PooledSparsification pool;
  pool.add(right_errors, right_confidences);
  pool.add(wrong_errors, wrong_confidences);
  const SparsificationCurve pooled = pool.curve(2);
  EXPECT_NEAR(pooled.epe[0], 0.5, 1e-9);
  EXPECT_NEAR(pooled.epe[1], 5.25, 1e-9);
  EXPECT_NEAR(pooled.oracle[0], 0.5, 1e-9);
  const SparsificationCurve per_image =
      SparsificationCurve::mean({sparsification_curve(right_errors, right_confidences, 2),
                                 sparsification_curve(wrong_errors, wrong_confidences, 2)});
  EXPECT_NEAR(per_image.epe[0], 5.25, 1e-9);
}

TEST(PooledSparsification, TiesCountAsTheirMeanAndConfidencesAreClamped) {
  PooledSparsification pool;
  EXPECT_THROW(pool.curve(), Error);
  // Four pixels on one level (1 and above clamp to the top one): the best quarter is their mean.
  pool.add({1, 2, 3, 6}, {1.0f, 2.0f, 1.0f, 1.5f});
  // Below 0 and NaN count as 0: last.
  pool.add({100, 200}, {-1.0f, std::nanf("")});
  const SparsificationCurve c = pool.curve(3);
  EXPECT_NEAR(c.epe[0], 3.0, 1e-9);          // two of the four top pixels, at their mean 3
  EXPECT_NEAR(c.epe[1], 3.0, 1e-9);          // all four
  EXPECT_NEAR(c.epe[2], 312.0 / 6, 1e-9);    // every pixel
  EXPECT_NEAR(c.oracle[0], 1.5, 1.0 / 256);  // the two lowest errors
  EXPECT_THROW(pool.add({1}, {}), Error);
}

}  // namespace
}  // namespace tristereo
