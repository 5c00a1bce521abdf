#include "classical/weighted_median.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <immintrin.h>
#include <opencv2/imgproc.hpp>

#include "classical/window_range.h"
#include "core/error.h"
#include "core/parallel.h"

namespace tristereo {

namespace {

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

namespace {

// The exact median searches each window's coarse keys (int16, monotonic in the value) for the
// lowest whose cumulative weight reaches half the total, one vector pass over the window a
// threshold, then settles the values of that key exactly. A window row is 16 lanes (up to 15
// columns), and the weights are summed in uint16 lanes: 15 rows of at most 4096.
constexpr int kLanes = 16, kMaxExactRadius = 7;
constexpr int16_t kNone = INT16_MAX;

// The keys (kNone where unknown or outside the image: never at or below a threshold) and the grey
// guide, padded so that every pixel's window of 16 lanes lies inside them, beside the values
// (not padded: only the few of the key found are read, all inside the image).
struct PaddedWindows {
  cv::Mat keys, grey;  // CV_16S, CV_8U; image pixel (x, y) at (x + r, y + r)
  cv::Mat values;      // the disparity itself
  int r;

  // The value at padded (x, y), which must lie inside the image.
  float value(int x, int y) const { return values.ptr<float>(y - r)[x - r]; }

  PaddedWindows(const cv::Mat& disparity, const cv::Mat& guide, int radius)
      : values(disparity), r(radius) {
    double top = 0;
    cv::minMaxLoc(disparity, nullptr, &top);
    // As fine as 1/256 px, coarser where the values are large, so that every key fits below kNone.
    if (!(top >= 1 && std::isfinite(top))) top = 1;
    scale = static_cast<float>(std::min(256.0, (kNone - 1) / top));
    const int h = disparity.rows, w = disparity.cols;
    const int right = kLanes - 1 - r;  // the last window's spare lanes
    keys.create(h + 2 * r, w + r + right, CV_16S);
    keys.setTo(kNone);
    cv::copyMakeBorder(guide, grey, r, r, r, right, cv::BORDER_CONSTANT, 0);
    for (int y = 0; y < h; ++y) {
      const float* d = disparity.ptr<float>(y);
      int16_t* k = keys.ptr<int16_t>(y + r) + r;
      for (int x = 0; x < w; ++x) k[x] = d[x] > 0 ? key(d[x]) : kNone;
    }
  }
  int16_t key(float v) const { return static_cast<int16_t>(std::min(kNone - 1.f, v * scale)); }

  float scale = 1;
};

// The portable median: 16 lanes of int16 / uint16 in GCC's vector extensions (AVX2 registers in
// the avx2 clone, SSE2 pairs in the default one).
typedef int16_t Keys16 __attribute__((vector_size(32)));
typedef uint16_t Weights16 __attribute__((vector_size(32)));

// The sum of the 16 lanes (at most 15 x 4096 each): pairs, then quadruples, in wider lanes.
__attribute__((always_inline)) inline int lane_total(Weights16 v) {
  typedef uint32_t U32x8 __attribute__((vector_size(32)));
  typedef uint64_t U64x4 __attribute__((vector_size(32)));
  const U32x8 pairs = (reinterpret_cast<U32x8>(v) & 0xffff) + (reinterpret_cast<U32x8>(v) >> 16);
  const U64x4 quads =
      (reinterpret_cast<U64x4>(pairs) & 0xffffffff) + (reinterpret_cast<U64x4>(pairs) >> 32);
  return static_cast<int>(quads[0] + quads[1] + quads[2] + quads[3]);
}

struct MedianScratch {
  float v[kLanes * kLanes + kLanes];
  int w[kLanes * kLanes + kLanes];
};

// One pixel's weighted median: the weights of its window by the grey difference to the centre,
// a bisection over the keys, then the exact values of the key found. Image pixel (x, y), its
// window's keys within lo..hi.
__attribute__((always_inline)) inline float pixel_median(const PaddedWindows& p, const int* weight,
                                                         int rows, int x, int y, int16_t lo,
                                                         int16_t hi, MedianScratch& scratch) {
  Keys16 keys[kLanes];
  Weights16 w[kLanes];
  const int centre = p.grey.at<uint8_t>(y + rows / 2, x + rows / 2);
  Keys16 lanes;  // the window's columns
  for (int j = 0; j < kLanes; ++j) lanes[j] = static_cast<int16_t>(j < rows ? -1 : 0);
  int index[kLanes * kLanes], looked_up[kLanes * kLanes];
  for (int i = 0; i < rows; ++i) {
    std::memcpy(&keys[i], p.keys.ptr<int16_t>(y + i) + x, sizeof keys[i]);
    const uint8_t* g = p.grey.ptr<uint8_t>(y + i) + x;
    for (int j = 0; j < kLanes; ++j) index[i * kLanes + j] = std::abs(g[j] - centre);
  }
  // One loop over all rows, which the compiler can turn into gathers.
  for (int n = 0; n < rows * kLanes; ++n) looked_up[n] = weight[index[n]];
  Weights16 totals = {};
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < kLanes; ++j) w[i][j] = static_cast<uint16_t>(looked_up[i * kLanes + j]);
    w[i] &= reinterpret_cast<Weights16>((keys[i] != kNone) & lanes);
    totals += w[i];
  }
  const int total = lane_total(totals);
  int below = 0;  // the weight of the keys below lo
  while (lo < hi) {
    const int16_t mid = static_cast<int16_t>(lo + (hi - lo) / 2);
    // Two partial sums halve the chain of adds that each step waits on.
    Weights16 sum[2] = {};
    for (int i = 0; i < rows; ++i) sum[i & 1] += w[i] & reinterpret_cast<Weights16>(keys[i] <= mid);
    const int at_or_below = lane_total(sum[0] + sum[1]);
    // Without branches: which way the bisection goes is a coin toss for the branch predictor.
    const bool up = 2 * at_or_below < total;
    below = up ? at_or_below : below;
    hi = up ? hi : mid;
    lo = up ? static_cast<int16_t>(mid + 1) : lo;
  }
  // The values of key lo, from the rows that hold any.
  int n = 0;
  for (int i = 0; i < rows; ++i) {
    const Keys16 at = (keys[i] == lo) & reinterpret_cast<Keys16>(w[i] != 0);
    typedef uint64_t Any __attribute__((vector_size(32)));
    const Any any = reinterpret_cast<Any>(at);
    if ((any[0] | any[1] | any[2] | any[3]) == 0) continue;
    const float* value = p.values.ptr<float>(y + i - p.r);
    for (int j = 0; j < kLanes; ++j) {
      // Every lane is written, the hits kept; a lane outside the image reads its edge instead.
      scratch.v[n] = value[std::clamp(x + j - p.r, 0, p.values.cols - 1)];
      scratch.w[n] = w[i][j];
      n += at[j] != 0;
    }
  }
  if (n == 0) return p.values.at<float>(y, x);  // not reached: the centre counts
  return weighted_select(scratch.v, scratch.w, n, total - 2 * static_cast<int64_t>(below));
}

// The pixels of row y to filter (known, and set in `where` if given), their medians into `out`.
template <typename PixelFn>
__attribute__((always_inline)) inline void for_each_pixel_of_row(const PaddedWindows& p,
                                                                 const WindowRange& range,
                                                                 const cv::Mat& disparity,
                                                                 const cv::Mat& where, int y,
                                                                 float* out, PixelFn&& median) {
  const float* d = disparity.ptr<float>(y);
  const float *low = range.low.ptr<float>(y), *high = range.high.ptr<float>(y);
  const uint8_t* mask = where.empty() ? nullptr : where.ptr<uint8_t>(y);
  for (int x = 0; x < disparity.cols; ++x) {
    if (!(d[x] > 0) || (mask && mask[x] == 0)) continue;
    out[x] = median(x, p.key(low[x]), p.key(high[x]));
  }
}

__attribute__((target_clones("avx2", "default"))) void median_row(
    const PaddedWindows& p, const int* weight, int radius, const WindowRange& range,
    const cv::Mat& disparity, const cv::Mat& where, int y, float* out) {
  MedianScratch scratch;
  for_each_pixel_of_row(p, range, disparity, where, y, out, [&](int x, int16_t lo, int16_t hi) {
    return pixel_median(p, weight, 2 * radius + 1, x, y, lo, hi, scratch);
  });
}

// The same median with AVX-512 (BW), on Art's 15 x 15 windows 1.6 times as fast as the portable
// kernel (docs/tri_sgm.md): two window rows a register, the weights looked up 32 at a time in the
// table held in eight registers (vpermi2w), the thresholds' compares in mask registers, and a
// search in quarters. GCC 12's AVX-512 headers warn of their own placeholder operands when inlined.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
class Avx512Median {
 public:
  __attribute__((target("avx512f,avx512bw")))
  Avx512Median(const PaddedWindows& p, const int* weight, int radius)
      : p_(p), rows_(2 * radius + 1) {
    alignas(64) uint16_t table[256];
    for (int k = 0; k < 256; ++k) {
      table[k] = static_cast<uint16_t>(weight[k]);
      wide_ = wide_ || (k >= 64 && weight[k] != 0);
    }
    for (int t = 0; t < 8; ++t) table_[t] = _mm512_load_si512(table + 32 * t);
    lanes_ = static_cast<__mmask32>(((1u << rows_) - 1) * 0x10001u);
    for (int i = 0; i < kPairs; ++i)
      keys_[i] = _mm512_set1_epi16(kNone), w_[i] = _mm512_setzero_si512();
  }

  // Called, not inlined, from the row's loop: its code is AVX-512, the loop's is not.
  __attribute__((target("avx512f,avx512bw"))) float operator()(int x, int y, int lo, int hi) {
    const int pairs = (rows_ + 1) / 2;
    const __m512i centre = _mm512_set1_epi16(p_.grey.at<uint8_t>(y + rows_ / 2, x + rows_ / 2));
    __m512i totals = _mm512_setzero_si512();
    for (int i = 0; i < pairs; ++i) {
      const int a = y + 2 * i, b = a + 1;
      const bool second = 2 * i + 1 < rows_;
      const __m256i ka = load256(p_.keys.ptr<int16_t>(a) + x);
      const __m256i kb = second ? load256(p_.keys.ptr<int16_t>(b) + x) : _mm256_set1_epi16(kNone);
      keys_[i] = _mm512_inserti64x4(_mm512_castsi256_si512(ka), kb, 1);
      const __m128i ga = load128(p_.grey.ptr<uint8_t>(a) + x);
      const __m128i gb = second ? load128(p_.grey.ptr<uint8_t>(b) + x) : ga;
      const __m512i grey =
          _mm512_cvtepu8_epi16(_mm256_inserti128_si256(_mm256_castsi128_si256(ga), gb, 1));
      const __mmask32 known = _mm512_cmpneq_epi16_mask(keys_[i], _mm512_set1_epi16(kNone));
      w_[i] = _mm512_maskz_mov_epi16(known & lanes_,
                                     look_up(_mm512_abs_epi16(_mm512_sub_epi16(grey, centre))));
      totals = _mm512_add_epi16(totals, w_[i]);  // at most 8 x 4096 a lane
    }
    const int total = lane_total(totals);
    int below = 0;  // the weight of the keys below lo
    // A search in quarters: three thresholds a step, whose sums run side by side, so that the
    // reductions' latency (the step's critical path) is paid half as often as by a bisection.
    while (lo < hi) {
      const int m[5] = {lo - 1, lo + (hi - lo) / 4, lo + (hi - lo) / 2, lo + 3 * (hi - lo) / 4, hi};
      int c[4] = {below, 0, 0, 0};
      for (int k = 1; k <= 3; ++k) c[k] = weight_at_or_below(static_cast<int16_t>(m[k]));
      // The quarter that holds the answer (the sums grow with the threshold), without branches.
      const int q = (2 * c[1] < total) + (2 * c[2] < total) + (2 * c[3] < total);
      lo = m[q] + 1, hi = m[q + 1], below = c[q];
    }
    int n = 0;
    for (int i = 0; i < pairs; ++i) {
      uint32_t at = _mm512_mask_cmpeq_epi16_mask(_mm512_test_epi16_mask(w_[i], w_[i]), keys_[i],
                                                 _mm512_set1_epi16(lo));
      if (at == 0) continue;
      alignas(64) uint16_t w[32];
      _mm512_store_si512(w, w_[i]);
      for (; at != 0; at &= at - 1) {
        const int bit = __builtin_ctz(at), row = y + 2 * i + bit / 16, lane = bit % 16;
        scratch_.v[n] = p_.value(x + lane, row), scratch_.w[n] = w[bit];
        ++n;
      }
    }
    if (n == 0) return p_.values.at<float>(y, x);  // not reached: the centre counts
    return weighted_select(scratch_.v, scratch_.w, n, total - 2 * static_cast<int64_t>(below));
  }

 private:
  __attribute__((target("avx512f,avx512bw"), always_inline)) static __m256i load256(
      const int16_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  }
  __attribute__((target("avx512f,avx512bw"), always_inline)) static __m128i load128(
      const uint8_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  }
  // The table's entries at 32 indices 0..255: each pair of registers covers 64 of them.
  __attribute__((target("avx512f,avx512bw"), always_inline)) __m512i look_up(__m512i k) const {
    const __m512i first = _mm512_permutex2var_epi16(table_[0], k, table_[1]);
    if (!wide_)
      return _mm512_maskz_mov_epi16(_mm512_cmplt_epu16_mask(k, _mm512_set1_epi16(64)), first);
    const __mmask32 bit6 = _mm512_test_epi16_mask(k, _mm512_set1_epi16(64));
    const __mmask32 bit7 = _mm512_test_epi16_mask(k, _mm512_set1_epi16(128));
    const __m512i low =
        _mm512_mask_blend_epi16(bit6, first, _mm512_permutex2var_epi16(table_[2], k, table_[3]));
    const __m512i high =
        _mm512_mask_blend_epi16(bit6, _mm512_permutex2var_epi16(table_[4], k, table_[5]),
                                _mm512_permutex2var_epi16(table_[6], k, table_[7]));
    return _mm512_mask_blend_epi16(bit7, low, high);
  }
  // The weight of the window's keys at or below t: all eight pairs (the unused ones weigh 0), in
  // two sums for a shorter chain of adds.
  __attribute__((target("avx512f,avx512bw"), always_inline)) int weight_at_or_below(
      int16_t t) const {
    const __m512i threshold = _mm512_set1_epi16(t);
    __m512i even = _mm512_setzero_si512(), odd = _mm512_setzero_si512();
    for (int i = 0; i < kPairs; i += 2) {
      even = _mm512_mask_add_epi16(even, _mm512_cmple_epi16_mask(keys_[i], threshold), even, w_[i]);
      odd = _mm512_mask_add_epi16(odd, _mm512_cmple_epi16_mask(keys_[i + 1], threshold), odd,
                                  w_[i + 1]);
    }
    return lane_total(_mm512_add_epi16(even, odd));
  }
  // The sum of the 32 lanes, unsigned.
  __attribute__((target("avx512f,avx512bw"), always_inline)) static int lane_total(__m512i v) {
    const __m512i lo = _mm512_cvtepu16_epi32(_mm512_castsi512_si256(v));
    const __m512i hi = _mm512_cvtepu16_epi32(_mm512_extracti64x4_epi64(v, 1));
    return _mm512_reduce_add_epi32(_mm512_add_epi32(lo, hi));
  }

  const PaddedWindows& p_;
  static constexpr int kPairs = (2 * kMaxExactRadius + 2) / 2;
  int rows_;
  bool wide_ = false;  // weights beyond a grey difference of 63
  __mmask32 lanes_;
  __m512i table_[8], keys_[kPairs], w_[kPairs];
  MedianScratch scratch_;
};

__attribute__((target("avx512f,avx512bw"))) void median_row_avx512(
    const PaddedWindows& p, const int* weight, int radius, const WindowRange& range,
    const cv::Mat& disparity, const cv::Mat& where, int y, float* out) {
  Avx512Median median(p, weight, radius);
  for_each_pixel_of_row(p, range, disparity, where, y, out,
                        [&](int x, int16_t lo, int16_t hi) { return median(x, y, lo, hi); });
}
#pragma GCC diagnostic pop

}  // namespace

cv::Mat weighted_median_exact(const cv::Mat& disparity, const cv::Mat& grey,
                              const WeightedMedianOptions& o, int threads, const cv::Mat& where,
                              MedianKernel kernel) {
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
  if (o.radius > kMaxExactRadius) {
    throw Error(fmt::format("weighted median: radius {} is over the exact median's {}", o.radius,
                            kMaxExactRadius));
  }
  int weight[256];  // by the absolute grey difference, in 1/4096
  for (int k = 0; k < 256; ++k) {
    weight[k] = static_cast<int>(std::lround(4096 * std::exp(-k * k / (2.0 * o.sigma * o.sigma))));
  }
  const int h = disparity.rows, r = o.radius;
  const PaddedWindows padded(disparity, grey, r);
  // Each window's smallest and largest known value: their keys bound the bisection.
  const WindowRange range = window_range(disparity, r);
  static const bool has_avx512 =
      __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
  const bool avx512 = has_avx512 && kernel == MedianKernel::kBest;
  parallel_for(h, threads, [&](int64_t y) {
    (avx512 ? median_row_avx512 : median_row)(padded, weight, r, range, disparity, where,
                                              static_cast<int>(y), out.ptr<float>(y));
  });
  return out;
}

}  // namespace tristereo
