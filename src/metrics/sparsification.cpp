#include "metrics/sparsification.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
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

// Mean error of the first k pixels of a ranking given level by level (count and error sum per
// level, the best first) for each fraction, as prefix_means; a level cut by k counts with its
// mean error.
std::vector<double> level_prefix_means(const std::vector<int64_t>& count,
                                       const std::vector<double>& sum, int64_t total,
                                       const std::vector<double>& fractions) {
  std::vector<double> out;
  const size_t levels = count.size();
  size_t i = 0;                 // the next level
  int64_t used = 0, taken = 0;  // pixels taken from that level, and in all
  double error = 0;
  for (double f : fractions) {
    const int64_t k = std::max<int64_t>(1, static_cast<int64_t>(f * total + 0.5));
    while (taken < k && i < levels) {
      const int64_t n = std::min(count[i] - used, k - taken);
      if (n > 0) error += sum[i] * (static_cast<double>(n) / static_cast<double>(count[i]));
      taken += n;
      used += n;
      if (used == count[i]) {
        ++i;
        used = 0;
      }
    }
    out.push_back(error / static_cast<double>(k));
  }
  return out;
}

// The pool's level of a confidence in [0, 1], the surest first: the top bits of the float 1 - c
// (exact for c >= 0.5), whose order is that of the positive floats.
size_t confidence_level(float c) {
  const float u = 1.0f - c;
  uint32_t bits = 0;
  std::memcpy(&bits, &u, sizeof bits);
  return bits >> 12;
}

std::vector<double> equal_fractions(int steps) {
  if (steps < 1) throw Error("sparsification: steps must be positive");
  std::vector<double> f;
  for (int s = 1; s <= steps; ++s) f.push_back(static_cast<double>(s) / steps);
  return f;
}

}  // namespace

SparsificationCurve sparsification_curve(const std::vector<float>& errors,
                                         const std::vector<float>& confidences, int steps) {
  if (errors.size() != confidences.size() || errors.empty()) {
    throw Error("sparsification: errors and confidences must be non-empty and of one length");
  }
  SparsificationCurve c;
  c.fractions = equal_fractions(steps);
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

PooledSparsification::PooledSparsification()
    : confidence_count_(kConfidenceLevels, 0),
      error_count_(static_cast<size_t>(kErrorLevelsPerPx * kMaxError), 0),
      confidence_sum_(kConfidenceLevels, 0.0),
      error_sum_(static_cast<size_t>(kErrorLevelsPerPx * kMaxError), 0.0) {}

void PooledSparsification::add(const std::vector<float>& errors,
                               const std::vector<float>& confidences) {
  if (errors.size() != confidences.size()) {
    throw Error("sparsification: errors and confidences must be of one length");
  }
  const int64_t last_error = static_cast<int64_t>(error_count_.size()) - 1;
  for (size_t p = 0; p < errors.size(); ++p) {
    const float c = confidences[p] > 0 ? std::min(confidences[p], 1.0f) : 0.0f;  // NaN: 0
    const double e = errors[p] > 0 ? errors[p] : 0.0;
    const size_t ci = confidence_level(c);
    const auto ei = std::min<int64_t>(last_error, static_cast<int64_t>(e * kErrorLevelsPerPx));
    ++confidence_count_[ci], confidence_sum_[ci] += e;
    ++error_count_[ei], error_sum_[ei] += e;
  }
  pixels_ += static_cast<int64_t>(errors.size());
}

void PooledSparsification::add(const PooledSparsification& other) {
  for (size_t i = 0; i < confidence_count_.size(); ++i) {
    confidence_count_[i] += other.confidence_count_[i];
    confidence_sum_[i] += other.confidence_sum_[i];
  }
  for (size_t i = 0; i < error_count_.size(); ++i) {
    error_count_[i] += other.error_count_[i];
    error_sum_[i] += other.error_sum_[i];
  }
  pixels_ += other.pixels_;
}

namespace {

std::vector<PooledSparsification::Level> nonzero_levels(const std::vector<int64_t>& count,
                                                        const std::vector<double>& sum) {
  std::vector<PooledSparsification::Level> levels;
  for (size_t i = 0; i < count.size(); ++i) {
    if (count[i] > 0) levels.push_back({static_cast<int64_t>(i), count[i], sum[i]});
  }
  return levels;
}

int64_t fill_levels(const std::vector<PooledSparsification::Level>& levels,
                    std::vector<int64_t>& count, std::vector<double>& sum, const char* what) {
  int64_t pixels = 0;
  for (const PooledSparsification::Level& l : levels) {
    if (l.index < 0 || l.index >= static_cast<int64_t>(count.size()) || l.count < 0 ||
        !(l.sum >= 0)) {
      throw Error(
          fmt::format("sparsification: a {} level {} ({} pixels, error sum {}) outside "
                      "the pool's {} levels",
                      what, l.index, l.count, l.sum, count.size()));
    }
    count[static_cast<size_t>(l.index)] += l.count;
    sum[static_cast<size_t>(l.index)] += l.sum;
    pixels += l.count;
  }
  return pixels;
}

}  // namespace

std::vector<PooledSparsification::Level> PooledSparsification::confidence_levels() const {
  return nonzero_levels(confidence_count_, confidence_sum_);
}

std::vector<PooledSparsification::Level> PooledSparsification::error_levels() const {
  return nonzero_levels(error_count_, error_sum_);
}

PooledSparsification PooledSparsification::from_levels(const std::vector<Level>& confidence,
                                                       const std::vector<Level>& error) {
  PooledSparsification p;
  p.pixels_ = fill_levels(confidence, p.confidence_count_, p.confidence_sum_, "confidence");
  if (fill_levels(error, p.error_count_, p.error_sum_, "error") != p.pixels_) {
    throw Error("sparsification: the confidence's and the oracle's levels hold different pixels");
  }
  return p;
}

SparsificationCurve PooledSparsification::curve(int steps) const {
  if (pixels_ == 0) throw Error("sparsification: no pixels pooled");
  SparsificationCurve c;
  c.fractions = equal_fractions(steps);
  c.epe = level_prefix_means(confidence_count_, confidence_sum_, pixels_, c.fractions);
  c.oracle = level_prefix_means(error_count_, error_sum_, pixels_, c.fractions);
  c.area = mean_of(c.epe);
  c.oracle_area = mean_of(c.oracle);
  return c;
}

}  // namespace tristereo
