#pragma once

// How well a confidence ranks a prediction's errors: the sparsification curve (the mean error of
// the most confident x % of pixels, as x shrinks) beside the oracle's (the x % with the lowest
// error), and the areas under both. A confidence that ranks errors perfectly matches the oracle.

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

}  // namespace tristereo
