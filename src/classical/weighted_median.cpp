#include "classical/weighted_median.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/weighted_median_filter.hpp>

#include "classical/window_range.h"
#include "core/error.h"
#include "core/parallel.h"

namespace tristereo {

namespace {

// ximgproc's filter clusters the guide's colours with draws from cv::theRNG(), so two calls on
// the same input differed (on a fifth of Art's pixels, by up to 40 px): the filter runs from a
// fixed state, and the caller's state is put back.
class FixedRngState {
 public:
  FixedRngState() : saved_(cv::theRNG().state) { cv::theRNG().state = 0x5eed5eedULL; }
  ~FixedRngState() { cv::theRNG().state = saved_; }
  FixedRngState(const FixedRngState&) = delete;
  FixedRngState& operator=(const FixedRngState&) = delete;

 private:
  uint64_t saved_;
};

// The lowest of v[0..n) whose cumulative weight (w >= 0) reaches half of `total` (2 * cumulative
// >= total, in integers: exact): quickselect with a three-way partition, so that runs of equal
// values end it at once.
float weighted_select(float* v, int* w, int n, int64_t total) {
  int lo = 0, hi = n;
  for (;;) {
    const float pivot = v[lo + (hi - lo) / 2];
    // [lo, lt) < pivot, [lt, i) == pivot, [gt, hi) > pivot.
    int lt = lo, i = lo, gt = hi;
    int64_t below = 0, equal = 0;
    while (i < gt) {
      if (v[i] < pivot) {
        below += w[i];
        std::swap(v[i], v[lt]), std::swap(w[i], w[lt]);
        ++lt, ++i;
      } else if (v[i] > pivot) {
        --gt;
        std::swap(v[i], v[gt]), std::swap(w[i], w[gt]);
      } else {
        equal += w[i];
        ++i;
      }
    }
    if (2 * below >= total && lt > lo) {
      hi = lt;
    } else if (2 * (below + equal) >= total || gt == hi) {
      return pivot;
    } else {
      total -= 2 * (below + equal);
      lo = gt;
    }
  }
}

}  // namespace

void WeightedMedianOptions::validate() const {
  if (radius < 0 || radius > kMaxRadius) {
    throw Error(fmt::format("weighted median: radius {} is not in [0, {}]", radius, kMaxRadius));
  }
  if (!(sigma >= kMinSigma && sigma <= kMaxSigma)) {
    throw Error(
        fmt::format("weighted median: sigma {} is not in [{}, {}]", sigma, kMinSigma, kMaxSigma));
  }
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    throw Error(fmt::format("weighted median: min_confidence {} is not in [0, 1]", min_confidence));
  }
}

cv::Mat weighted_median_refine(const cv::Mat& disparity, const cv::Mat& guide,
                               const WeightedMedianOptions& o, const cv::Mat& confidence) {
  o.validate();
  if (disparity.type() != CV_32FC1) throw Error("weighted median: the disparity must be CV_32FC1");
  if (guide.size() != disparity.size() || (guide.type() != CV_32FC3 && guide.type() != CV_8UC3)) {
    throw Error("weighted median: the guide must be a 3-channel image of the disparity's size");
  }
  if (!confidence.empty() &&
      (confidence.size() != disparity.size() || confidence.type() != CV_32FC1)) {
    throw Error("weighted median: the confidence must be CV_32FC1 of the disparity's size");
  }
  if (!o.enabled()) return disparity.clone();
  cv::Mat guide8 = guide;
  if (guide.type() == CV_32FC3) guide.convertTo(guide8, CV_8UC3, 255.0);
  const cv::Mat known = disparity > 0;
  const cv::Mat sources = !confidence.empty() && o.min_confidence > 0
                              ? cv::Mat(known & (confidence >= o.min_confidence))
                              : known;
  cv::Mat out;
  {
    FixedRngState fixed;
    cv::ximgproc::weightedMedianFilter(guide8, disparity, out, o.radius, o.sigma,
                                       cv::ximgproc::WMF_EXP, sources / 255);  // a 0-1 mask
  }
  // ximgproc gives 0 where a window has no source.
  disparity.copyTo(out, (out <= 0) | (known == 0));
  return out;
}

namespace {

constexpr int kMaxKey = (1 << 20) - 1;
// A disparity's radix key: 1/1024 px, clamped to 20 bits (larger values share the last key).
int radix_key(float v) { return std::min(static_cast<int>(v * 1024.f), kMaxKey); }
// The shift that puts keys lo..hi in at most 256 bins.
int radix_shift(int lo, int hi) {
  int shift = 0;
  while (((hi - lo) >> shift) > 255) ++shift;
  return shift;
}

// One pixel's weighted median, by radix select: the window's keys in 256 bins over its own key
// range; a histogram of the weights finds the bin where the cumulative weight reaches half, the
// window shrinks to that bin's values, and so on until weighted_select settles the few left.
// The passes have no data-dependent branches: weighted_select on the whole window mispredicted
// about every other comparison (0.28 s at 555 x 695 in 9 x 9 windows, against 0.065 s this way).
class PixelMedian {
 public:
  explicit PixelMedian(int n) : v_(n), w_(n), k_(n) {}

  // The median over `window` of the keys (hole: -1), values and guide, the window's keys within
  // lo..hi, weighed by the grey difference to `centre`.
  float operator()(const cv::Mat& keys, const cv::Mat& values, const cv::Mat& grey,
                   const int* weight, cv::Rect window, int centre, int lo, int hi) {
    int shift = radix_shift(lo, hi);
    const int y0 = window.y, y1 = window.y + window.height, x0 = window.x,
              x1 = window.x + window.width;
    float* v = v_.data();
    int *w = w_.data(), *k = k_.data();
    int n = 0;
    int64_t total = 0;
    for (int y = y0; y < y1; ++y) {
      const int* key = keys.ptr<int>(y);
      const float* d = values.ptr<float>(y);
      const uint8_t* g = grey.ptr<uint8_t>(y);
      for (int x = x0; x < x1; ++x, ++n) {
        v[n] = d[x];
        w[n] = key[x] >= 0 ? weight[std::abs(g[x] - centre)] : 0;
        k[n] = std::max(key[x] - lo, 0);  // relative to lo; a hole (weight 0) at 0
        histogram_[k[n] >> shift] += w[n];
        total += w[n];
      }
    }
    int64_t rest = total;
    int chosen = choose((hi - lo) >> shift, rest);
    // Within the chosen bin: more digits while many values are left.
    for (;;) {
      int m = 0;
      for (int i = 0; i < n; ++i) {
        const int in = static_cast<int>((k[i] >> shift) == chosen) & static_cast<int>(w[i] > 0);
        v[m] = v[i], w[m] = w[i], k[m] = k[i];
        m += in;
      }
      n = m;
      if (n <= 16 || shift == 0) break;
      lo = *std::min_element(k, k + n), hi = *std::max_element(k, k + n);
      if (hi == lo) break;
      shift = radix_shift(lo, hi);
      for (int i = 0; i < n; ++i) {
        k[i] -= lo;
        histogram_[k[i] >> shift] += w[i];
      }
      chosen = choose((hi - lo) >> shift, rest);
    }
    return weighted_select(v, w, n, rest);
  }

 private:
  // The first bin of 0..last where 2 x the cumulative weight reaches `rest`; `rest` less twice
  // the weight below it. Clears the bins.
  int choose(int last, int64_t& rest) {
    int64_t below = 0;
    int bin = 0;
    for (; bin < last && 2 * (below + histogram_[bin]) < rest; ++bin) below += histogram_[bin];
    rest -= 2 * below;
    std::fill(histogram_, histogram_ + last + 1, 0);
    return bin;
  }

  std::vector<float> v_;
  std::vector<int> w_, k_;
  int histogram_[256] = {};
};

}  // namespace

cv::Mat weighted_median_exact(const cv::Mat& disparity, const cv::Mat& grey,
                              const WeightedMedianOptions& o, int threads, const cv::Mat& where) {
  o.validate();
  if (disparity.type() != CV_32FC1) throw Error("weighted median: the disparity must be CV_32FC1");
  if (grey.size() != disparity.size() || grey.type() != CV_8UC1) {
    throw Error("weighted median: the guide must be a grey 8-bit image of the disparity's size");
  }
  if (!where.empty() && (where.size() != disparity.size() || where.type() != CV_8UC1)) {
    throw Error("weighted median: the mask must be CV_8UC1 of the disparity's size");
  }
  cv::Mat out = disparity.clone();
  if (!o.enabled()) return out;
  int weight[256];  // by the absolute grey difference, in 1/4096
  for (int k = 0; k < 256; ++k) {
    weight[k] = static_cast<int>(std::lround(4096 * std::exp(-k * k / (2.0 * o.sigma * o.sigma))));
  }
  const int h = disparity.rows, w = disparity.cols, r = o.radius;
  // Keys (holes -1), and each window's smallest and largest known value: radix_key is monotonic,
  // so the keys of those are the window's key range.
  cv::Mat keys(h, w, CV_32S);
  for (int y = 0; y < h; ++y) {
    const float* d = disparity.ptr<float>(y);
    int* k = keys.ptr<int>(y);
    for (int x = 0; x < w; ++x) k[x] = d[x] > 0 ? radix_key(d[x]) : -1;
  }
  const WindowRange range = window_range(disparity, r);
  parallel_for(h, threads, [&](int64_t yy) {
    const int y = static_cast<int>(yy), y0 = std::max(0, y - r), y1 = std::min(h - 1, y + r);
    PixelMedian median((2 * r + 1) * (2 * r + 1));
    float* row = out.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      if (keys.at<int>(y, x) < 0 || (!where.empty() && where.at<uint8_t>(y, x) == 0)) continue;
      const int x0 = std::max(0, x - r), x1 = std::min(w - 1, x + r);
      row[x] = median(keys, disparity, grey, weight, cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1),
                      grey.at<uint8_t>(y, x), radix_key(range.low.at<float>(y, x)),
                      radix_key(range.high.at<float>(y, x)));
    }
  });
  return out;
}

}  // namespace tristereo
