#include "metrics/sparsification.h"

#include <algorithm>
#include <numeric>

#include "core/error.h"

namespace tristereo {

namespace {

// Mean of the first k of `sorted` errors for each fraction: prefix sums.
std::vector<double> prefix_means(const std::vector<float>& errors, const std::vector<size_t>& order,
                                 const std::vector<double>& fractions) {
  std::vector<double> prefix(order.size() + 1, 0.0);
  for (size_t i = 0; i < order.size(); ++i) prefix[i + 1] = prefix[i] + errors[order[i]];
  std::vector<double> out;
  for (double f : fractions) {
    const size_t k = std::max<size_t>(1, static_cast<size_t>(f * order.size() + 0.5));
    out.push_back(prefix[k] / static_cast<double>(k));
  }
  return out;
}

double mean_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

}  // namespace

SparsificationCurve sparsification_curve(const std::vector<float>& errors,
                                         const std::vector<float>& confidences, int steps) {
  if (errors.size() != confidences.size() || errors.empty()) {
    throw Error("sparsification: errors and confidences must be non-empty and of one length");
  }
  if (steps < 1) throw Error("sparsification: steps must be positive");
  SparsificationCurve c;
  for (int s = 1; s <= steps; ++s) c.fractions.push_back(static_cast<double>(s) / steps);
  std::vector<size_t> order(errors.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return confidences[a] > confidences[b]; });
  c.epe = prefix_means(errors, order, c.fractions);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return errors[a] < errors[b]; });
  c.oracle = prefix_means(errors, order, c.fractions);
  c.area = mean_of(c.epe);
  c.oracle_area = mean_of(c.oracle);
  return c;
}

SparsificationCurve SparsificationCurve::mean(const std::vector<SparsificationCurve>& curves) {
  SparsificationCurve m;
  if (curves.empty()) return m;
  m.fractions = curves.front().fractions;
  m.epe.assign(m.fractions.size(), 0.0);
  m.oracle.assign(m.fractions.size(), 0.0);
  const double n = static_cast<double>(curves.size());
  for (const SparsificationCurve& c : curves) {
    if (c.fractions != m.fractions) throw Error("sparsification: curves of different fractions");
    for (size_t i = 0; i < m.fractions.size(); ++i) {
      m.epe[i] += c.epe[i] / n;
      m.oracle[i] += c.oracle[i] / n;
    }
  }
  m.area = mean_of(m.epe);
  m.oracle_area = mean_of(m.oracle);
  return m;
}

}  // namespace tristereo
