#pragma once

// How well a confidence ranks a prediction's errors: the sparsification curve (the mean error of
// the most confident x % of pixels, as x shrinks) beside the oracle's (the x % with the lowest
// error), and the areas under both. A confidence that ranks errors perfectly matches the oracle.

#include <cstdint>
#include <vector>

namespace tristereo {

struct SparsificationCurve {
  std::vector<double> fractions;     // kept share of the pixels, ascending, last 1
  std::vector<double> epe;           // mean error of the most confident `fraction` of the pixels
  std::vector<double> oracle;        // mean error of the lowest-error `fraction`
  double area = 0, oracle_area = 0;  // mean over the fractions (equal steps)

  // The curve as the mean of several images' curves (same fractions).
  static SparsificationCurve mean(const std::vector<SparsificationCurve>& curves);
};

// `errors` and `confidences` per pixel (same length, at least one); `steps` equal fractions
// 1/steps .. 1. Ties in confidence keep the pixels' order.
SparsificationCurve sparsification_curve(const std::vector<float>& errors,
                                         const std::vector<float>& confidences, int steps = 10);

// The curve over the pixels of many images pooled, as one ranking: it asks whether a threshold on
// the confidence means the same in every image (what --min-confidence relies on), where the mean
// of per-image curves asks only how each image ranks its own pixels; an image whose pixels are
// all wrong but all sure keeps the latter from halving the error at any confidence. Memory does
// not grow with the pixels: confidences c (clamped to [0, 1]) count in levels of 1 - c at a
// relative 1/2048 (the top bits of its float: a probability mass saturates near 1, where the
// ranking of the surest pixels lives, and levels of c itself merged 40 % of the network's pixels
// into one), and the oracle's errors in levels of 1 / kErrorLevelsPerPx px up to kMaxError px,
// each level holding its pixels' count and error sum; so the curve is exact where no two pixels
// share a confidence level (pixels that do count as their mean), the oracle within 1 / 256 px.
class PooledSparsification {
 public:
  static constexpr int kConfidenceLevels = (0x3F800000 >> 12) + 1;  // 1.0f's bits, shifted
  static constexpr int kErrorLevelsPerPx = 256;
  static constexpr double kMaxError = 1024.0;

  PooledSparsification();
  // One image's scored pixels (same length; errors >= 0).
  void add(const std::vector<float>& errors, const std::vector<float>& confidences);
  // Another pool's pixels (shards of one evaluation, combined).
  void add(const PooledSparsification& other);
  int64_t pixels() const { return pixels_; }

  // The non-empty levels of the confidence's and the oracle's rankings (a level's pixels and
  // their error sum), and a pool made of such levels: what a file keeps of a pool.
  struct Level {
    int64_t index = 0, count = 0;
    double sum = 0;
  };
  std::vector<Level> confidence_levels() const;
  std::vector<Level> error_levels() const;
  // Throws Error where a level lies outside the pool's or the two rankings hold different
  // pixel counts.
  static PooledSparsification from_levels(const std::vector<Level>& confidence,
                                          const std::vector<Level>& error);
  // `steps` equal fractions 1/steps .. 1; throws Error if no pixel was added.
  SparsificationCurve curve(int steps = 10) const;

 private:
  std::vector<int64_t> confidence_count_, error_count_;
  std::vector<double> confidence_sum_, error_sum_;
  int64_t pixels_ = 0;
};

}  // namespace tristereo
