#pragma once

// Multi-baseline semi-global matching for a trinocular rig (Okutomi & Kanade's sum of pair costs
// over one disparity axis, aggregated along 8 paths as Hirschmüller's SGM): the narrow L-M pair
// removes the wide pair's ambiguities, the wide L-R pair gives precision. The classical
// trinocular baseline and fast fallback (`--method tri-sgm`).
//
// One dispatch point between the reference formulation (plain loops, the oracle the tests hold
// the fast one to) and the fast one (vectorised rows, two sweeps in parallel): `TriSgmKernel`.

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "classical/cost_network.h"
#include "core/disparity_range.h"

namespace tristereo {

enum class TriSgmViews {
  kBoth,    // L-R and L-M, occlusion-aware sum
  kWide,    // L-R alone (and stereo pairs)
  kNarrow,  // L-M alone, at d / r
};
// "both" | "wide" | "narrow"; throws Error naming the value otherwise.
TriSgmViews parse_tri_sgm_views(const std::string& name);
const char* tri_sgm_views_name(TriSgmViews views);

enum class TriSgmKernel { kReference, kFast };

// What a pair's cost is: the census distance, or the learned one (classical/cost_network.h).
enum class TriSgmCost { kCensus, kLearned };
// "census" | "learned"; throws Error naming the value otherwise.
TriSgmCost parse_tri_sgm_cost(const std::string& name);
const char* tri_sgm_cost_name(TriSgmCost cost);

struct TriSgmOptions {
  int maxdisp = kDefaultMaxdisp;  // wide-scale disparities 0 .. maxdisp - 1
  double ratio = 2.0;             // r = b_LR / b_LM >= 1
  TriSgmViews views = TriSgmViews::kBoth;
  // Pair costs are 9 x 7 census Hamming distances (0..63), or the learned cost on the same
  // scale; the matching cost is their sum (or twice the one pair's), 0..126.
  TriSgmCost cost = TriSgmCost::kCensus;
  std::shared_ptr<const CostNetwork> cost_network;  // the learned cost's network (kLearned)
  // The learned pair cost: scale * (1 - similarity), plus census_weight times the census
  // distance (1/16 steps; 0: the learned cost alone), the gradient term as for census, the sum
  // capped at 63. Chosen on the 13 training sets with the penalties kept (docs/tri_sgm.md): scale
  // 32 and half the census distance gave 1.034 px / 3.99 % there, against 1.272 / 4.39 for the
  // learned cost alone (without the gradient term) and 1.208 / 4.83 for census.
  double learned_scale = 32;
  double census_weight = 0.5;
  // The same where one pair is matched (a stereo pair, or views kWide or kNarrow), chosen by
  // cross-validation by scene over the 17 Middlebury sets: the triples' settings lost to census
  // as pairs (1.863 px / 8.19 % against 1.649 / 7.70), a small learned share on the whole census
  // distance won (1.631 / 7.64; docs/tri_sgm.md).
  double pair_learned_scale = 8;
  double pair_census_weight = 1;
  double scale_for(TriSgmViews v) const {
    return v == TriSgmViews::kBoth ? learned_scale : pair_learned_scale;
  }
  double census_weight_for(TriSgmViews v) const {
    return v == TriSgmViews::kBoth ? census_weight : pair_census_weight;
  }
  int occlusion_penalty = 8;  // a pair whose cost exceeds the other's by more counts as occluded
  // An intensity term added to each pair's census distance (the sum capped at 63): weight times
  // the Birchfield-Tomasi dissimilarity of the grey values, truncated at intensity_cap. Census
  // alone cannot tell neighbouring disparities apart in dark, flat regions (its bits there are
  // noise); the intensity term can. Weight in 1/16 steps; 0: census alone.
  double intensity_weight = 0.0;
  int intensity_cap = 32;
  // The same term on the horizontal gradient (horizontal_gradient: Sobel, clipped to +-63), as
  // SGBM's pre-filter: it sees the texture census misses in dark, flat regions but ignores an
  // exposure offset between the cameras, which made the intensity term lose on the held-out
  // pairs. Chosen on the 13 training sets (docs/tri_sgm.md): weight 2, cap 8 gave 1.586 px /
  // 6.10 % there against 1.674 / 6.47 for census alone.
  double gradient_weight = 2.0;
  int gradient_cap = 8;
  // P1 and uniqueness chosen on the 13 training sets of configs/bundled_real.json (never the
  // validation or test sets): P1 30 and no uniqueness test gave 1.77 px / 6.81 % there, against
  // 1.98 / 7.66 with the first settings (P1 10, uniqueness 0.05); docs/tri_sgm.md.
  int p1 = 30, p2 = 140;    // smoothness penalties on the 0..126 cost scale
  int p2_gradient = 24;     // P2 shrinks across intensity edges: P2 * g / (g + |dI|)
  double uniqueness = 0.0;  // the best must beat the second best (beyond +-1) by this share
  int lr_max_diff = 1;      // left-right consistency on the aggregated costs, px; < 0: off
  // A median of the disparities before the speckle filter, as in Hirschmueller's SGM: it removes
  // isolated outliers and sub-pixel noise. Weighted under the Left grey image
  // (weighted_median_exact: a neighbour weighs exp(-dI^2 / 2 sigma^2), holes left out), it also
  // moves depth edges to the image's edges: 9 x 9 at sigma 10 gave 1.385 px / 5.38 % on the 13
  // training sets against 1.499 / 5.90 for the plain 3 x 3 median (median_sigma 0:
  // median_filter_disparity) and 1.604 / 6.15 without (docs/tri_sgm.md). Where a window's
  // disparities span at most median_span px (no edge, no outlier) the plain 3 x 3 median can
  // stand in for it: 1.396 / 5.40 at 4 px, for a third of its time. A 15 x 15 window everywhere
  // is the best on the training sets (1.372 / 5.27) and, since the median's search runs in vector
  // registers, fast enough for the default (docs/tri_sgm.md).
  int median = 15;             // window side: 0 (off); 3 or 5 plain; odd 3..15 weighted
  double median_sigma = 10.0;  // grey levels; 0: the plain median
  double median_span = 0.0;    // px; 0: the weighted median everywhere
  int speckle_window = 100;    // pixels; 0: off
  double speckle_range = 2.0;  // px
  bool fill = false;           // holes filled by the background (else 0 = unknown)
  int threads = 2;
  TriSgmKernel kernel = TriSgmKernel::kFast;

  void validate() const;  // throws Error naming the bad field
};

// An allocator that leaves new elements uninitialised (a volume written in full need not be
// zeroed first: at KITTI size that is 100 MB of memset).
template <typename T>
struct UninitialisedAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// H x W x D costs, d fastest; zeroed, or uninitialised for one that is written in full.
template <typename T>
struct Volume {
  int height = 0, width = 0, depth = 0;
  std::vector<T, UninitialisedAllocator<T>> data;
  Volume() = default;
  Volume(int h, int w, int d, bool zeroed = true)
      : height(h), width(w), depth(d), data(size_t(h) * w * d) {
    if (zeroed) std::fill(data.begin(), data.end(), T{});
  }
  T* at(int y, int x) { return data.data() + (size_t(y) * width + x) * depth; }
  const T* at(int y, int x) const { return data.data() + (size_t(y) * width + x) * depth; }
};

// Grey 8-bit images (CV_8UC1, one size; middle may be empty for kWide).
struct TriSgmImages {
  cv::Mat left, middle, right;
};

// RGB float [0, 1] (or 8-bit) views as the matcher's grey 8-bit images.
TriSgmImages tri_sgm_images(const cv::Mat& left, const cv::Mat& middle, const cv::Mat& right);

// The 9 x 7 census transform (borders replicated): bit k is set where neighbour k (row-major,
// the centre left out) is darker than the centre.
struct CensusImage {
  int height = 0, width = 0;
  std::vector<uint64_t> bits;
  uint64_t at(int y, int x) const { return bits[size_t(y) * width + x]; }
};
CensusImage census_transform(const cv::Mat& grey);

// The Birchfield-Tomasi dissimilarity of pixel xa of row a and xb of row b: the smaller of the
// distances from each value to the other row's linearly interpolated interval within +-1/2 px.
int birchfield_tomasi(const uint8_t* a, int xa, int wa, const uint8_t* b, int xb, int wb);

// The horizontal gradient as the gradient term sees it: 3 x 3 Sobel of an 8-bit grey image
// (borders replicated), clipped to [-63, 63] and offset by 63 (8-bit, 0..126).
cv::Mat horizontal_gradient(const cv::Mat& grey);

// One pair's cost (0..63): the census distance plus a Birchfield-Tomasi term, with the weight in
// sixteenths (std::lround(16 * weight)); the gradient term adds to the result the same way.
inline int pair_cost(int hamming, int bt, int weight16, int cap) {
  return std::min(63, hamming + ((std::min(bt, cap) * weight16 + 8) >> 4));
}

// The narrow pair's cost at a fractional shift q (0..63): Catmull-Rom interpolation of its costs
// m, a, b, c at the whole shifts floor(q) - 1 .. floor(q) + 2 (at q < 1, m is the cost at 0),
// f = 256 * (q - floor(q)), rounded and clamped to 0..63; linear between a and b where m or c is
// unknown (< 0: that shift leaves the image). Linear interpolation alone has its minima at whole
// shifts, so the narrow pair pulled estimates to whole narrow disparities (even wide ones at
// r = 2): on the 13 training sets cubic gives 1.674 px / 6.47 % against 1.771 / 6.81.
struct CubicWeights {
  int m, a, b, c;  // in 1/1024, summing to 1024
};
CubicWeights cubic_weights(int f);
inline int interpolate_cost(int m, int a, int b, int c, int f, const CubicWeights& w) {
  if (f == 0) return a;
  if (m < 0 || c < 0) return (a * (256 - f) + b * f + 128) >> 8;
  return std::clamp((m * w.m + a * w.a + b * w.b + c * w.c + 512) >> 10, 0, 63);
}

// How the two pair costs (each 0..63; -1 where the shifted pixel leaves the image) make the
// matching cost (0..126) under `views`.
int combine_pair_costs(int wide, int narrow, TriSgmViews views, int occlusion_penalty);

// The matching cost over d = 0 .. maxdisp - 1 (0..126).
Volume<uint8_t> tri_sgm_cost(const TriSgmImages& images, const TriSgmOptions& options);

// The sum of the 8 path costs L_r (SGM), with P2 adapted to the Left image's gradient.
Volume<uint16_t> tri_sgm_aggregate(const Volume<uint8_t>& cost, const cv::Mat& left_grey,
                                   const TriSgmOptions& options);

struct TriSgmResult {
  cv::Mat disparity;   // CV_32FC1, wide scale; 0 = invalid (unless filled)
  cv::Mat confidence;  // CV_32FC1 in [0, 1]: the relative margin of the best cost; 0 = invalid
};

// The k x k median (k = 3 or 5) of a disparity map in place, holes (<= 0) counted as values of
// the window: a pixel whose median is a hole keeps its own value, and holes stay holes.
void median_filter_disparity(cv::Mat& disparity, int k);

// tri-sgm's median of `disparity` in place (TriSgmOptions::median, median_sigma, median_span):
// the weighted median under `left_grey` where a window spans more than median_span px, the
// plain 3 x 3 median elsewhere; or the plain k x k median.
void tri_sgm_median(cv::Mat& disparity, const cv::Mat& left_grey, const TriSgmOptions& options);

// Winner-takes-all with parabolic sub-pixel refinement, uniqueness, left-right check (on the
// aggregated costs, Right view's disparity by the diagonal search), median (weighted under
// `left_grey`), speckle filter, confidence.
TriSgmResult tri_sgm_select(const Volume<uint16_t>& aggregated, const cv::Mat& left_grey,
                            const TriSgmOptions& options);
// The same with the left-right check's view given by its share of the disparity (the view at
// x - share * d; 0 < share): tri_sgm_select checks against M (1 / ratio) where M is matched, R
// (1) otherwise.
TriSgmResult tri_sgm_select(const Volume<uint16_t>& aggregated, const cv::Mat& left_grey,
                            const TriSgmOptions& options, double lr_share);

// The whole matcher on RGB views (CV_32FC3 in [0, 1]); a stereo pair: middle empty or the
// right image itself, and kWide.
TriSgmResult tri_sgm(const cv::Mat& left, const cv::Mat& middle, const cv::Mat& right,
                     const TriSgmOptions& options);

// The census-distance kernel this CPU runs (the dispatch point's choice): "AVX-512 VPOPCNTDQ",
// "AVX2" (the compiler's clone) or "x86-64".
const char* tri_sgm_census_kernel();

}  // namespace tristereo
