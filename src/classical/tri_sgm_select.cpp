#include "classical/tri_sgm.h"

// tri-sgm's selection: the winner of the aggregated costs with its sub-pixel parabola, the
// uniqueness test and the left-right check on the aggregated costs, the confidence, and the
// post-filters (the weighted median under the Left view, the speckle filter, the fill).

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "classical/hole_fill.h"
#include "classical/weighted_median.h"
#include "classical/window_range.h"
#include "core/error.h"
#include "core/parallel.h"

namespace tristereo {

namespace {

__attribute__((target_clones("avx2", "default"))) int min_of(const uint16_t* c, int n) {
  uint16_t m = 0xffff;
  for (int d = 0; d < n; ++d) m = std::min(m, c[d]);
  return m;
}

// The scatter of the left-right check, per pixel: every level's cost packed as cost << 16 | d
// (so that one minimum keeps the lowest cost and, among equal ones, the lowest d), the best of
// the levels that share each offset k = 0 .. last (offset non-decreasing in d), then
// other[x - k] = min(other[x - k], that best) for k <= x, as one contiguous minimum. Each level
// straight into its slot made the levels that share a slot (r > 1) wait on each other's stores.
class LrScatter {
 public:
  explicit LrScatter(const std::vector<int>& offset) : last_(offset.back()), dn_(offset.size()) {
    const int dn = static_cast<int>(offset.size());
    std::vector<int> first(last_ + 2, dn);
    for (int d = dn - 1; d >= 0; --d) first[offset[d]] = d;
    int widest = 1;
    for (int k = 0; k <= last_; ++k) widest = std::max(widest, first[k + 1] - first[k]);
    // Pass j reads level min(first[k] + j, the segment's last): a segment's levels, repeated.
    level_.assign(size_t(widest) * (last_ + 1), 0);
    for (int j = 0; j < widest; ++j) {
      for (int k = 0; k <= last_; ++k) {
        level_[size_t(j) * (last_ + 1) + (last_ - k)] = std::min(first[k] + j, first[k + 1] - 1);
      }
    }
    passes_ = widest;
  }

  // A row's buffers: the packed costs (dn) and each offset's best (last + 1).
  struct Scratch {
    std::vector<uint32_t> packed, reversed;
  };
  Scratch scratch() const { return {std::vector<uint32_t>(dn_), std::vector<uint32_t>(last_ + 1)}; }

  // Returns the pixel's best level packed (cost << 16 | d).
  uint32_t operator()(const uint16_t* c, int x, uint32_t* other, Scratch& scratch) const {
    const int dn = static_cast<int>(dn_), n = last_ + 1;
    uint32_t* p = scratch.packed.data();
    uint32_t* r = scratch.reversed.data();
    pack(c, dn, p);
    for (int i = 0; i < n; ++i) r[i] = p[level_[i]];
    for (int j = 1; j < passes_; ++j) {
      const int* level = &level_[size_t(j) * n];
      for (int i = 0; i < n; ++i) r[i] = std::min(r[i], p[level[i]]);
    }
    const int lo = std::max(0, x - last_);
    min_into(r + (lo - (x - last_)), x - lo + 1, other + lo);
    return min_packed(p, dn);
  }

 private:
  __attribute__((target_clones("avx2", "default"))) static void pack(const uint16_t* c, int dn,
                                                                     uint32_t* p) {
    for (int d = 0; d < dn; ++d) p[d] = (static_cast<uint32_t>(c[d]) << 16) | uint32_t(d);
  }
  __attribute__((target_clones("avx2", "default"))) static void min_into(const uint32_t* from,
                                                                         int n, uint32_t* to) {
    for (int i = 0; i < n; ++i) to[i] = std::min(to[i], from[i]);
  }
  __attribute__((target_clones("avx2", "default"))) static uint32_t min_packed(const uint32_t* p,
                                                                               int n) {
    uint32_t m = std::numeric_limits<uint32_t>::max();
    for (int i = 0; i < n; ++i) m = std::min(m, p[i]);
    return m;
  }

  int last_, passes_ = 1;
  size_t dn_;
  std::vector<int> level_;
};

}  // namespace

TriSgmResult tri_sgm_select(const Volume<uint16_t>& s, const cv::Mat& left_grey,
                            const TriSgmOptions& o) {
  // The other view of the left-right check: R (x - d), or M (x - d / r) when M is matched too.
  return tri_sgm_select(s, left_grey, o, o.views != TriSgmViews::kWide ? 1.0 / o.ratio : 1.0);
}

TriSgmResult tri_sgm_select(const Volume<uint16_t>& s, const cv::Mat& left_grey,
                            const TriSgmOptions& o, double lr_share) {
  CV_Assert(lr_share > 0);
  const int h = s.height, w = s.width, dn = s.depth;
  std::vector<int> offset(dn);
  for (int d = 0; d < dn; ++d) offset[d] = static_cast<int>(std::lround(d * lr_share));
  TriSgmResult r;
  r.disparity = cv::Mat::zeros(h, w, CV_32F);
  r.confidence = cv::Mat::zeros(h, w, CV_32F);
  const LrScatter scatter(offset);  // its tables, one for every row
  parallel_for(h, o.threads, [&](int64_t yy) {
    const int y = static_cast<int>(yy);
    // The other view's best per pixel, packed as cost << 16 | d: one branch-free minimum keeps
    // the lowest cost and, among equal costs, the lowest d.
    std::vector<int> best(w, -1);
    std::vector<uint32_t> other(w, std::numeric_limits<uint32_t>::max());
    LrScatter::Scratch scratch = scatter.scratch();
    float* disparity = r.disparity.ptr<float>(y);
    float* confidence = r.confidence.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const uint16_t* c = s.at(y, x);
      // The other view's disparity by the diagonal search of the same costs, as a scatter.
      const uint32_t packed = scatter(c, x, other.data(), scratch);
      const int m = static_cast<int>(packed >> 16), b = static_cast<int>(packed & 0xffff);
      const int below = b > 1 ? min_of(c, b - 1) : std::numeric_limits<int>::max();
      const int above =
          b + 2 < dn ? min_of(c + b + 2, dn - b - 2) : std::numeric_limits<int>::max();
      const int second = std::min(below, above);
      const double margin = second == std::numeric_limits<int>::max()
                                ? 1.0
                                : (second - m) / std::max(1.0, static_cast<double>(second));
      if (margin < o.uniqueness) continue;
      double d = b;
      if (b > 0 && b + 1 < dn) {
        const int denom = c[b - 1] - 2 * c[b] + c[b + 1];
        if (denom > 0) d += 0.5 * (c[b - 1] - c[b + 1]) / denom;
      }
      best[x] = b;
      disparity[x] = static_cast<float>(d);
      confidence[x] = static_cast<float>(std::clamp(margin, 0.0, 1.0));
    }
    if (o.lr_max_diff < 0) return;
    for (int x = 0; x < w; ++x) {
      if (best[x] < 0) continue;
      const int xo = x - offset[best[x]];
      if (xo >= 0 && std::abs(static_cast<int>(other[xo] & 0xffff) - best[x]) > o.lr_max_diff) {
        disparity[x] = 0;
        confidence[x] = 0;
      }
    }
  });
  tri_sgm_median(r.disparity, left_grey, o);
  if (o.speckle_window > 0) {
    cv::Mat fixed;
    r.disparity.convertTo(fixed, CV_16S, 16.0);
    fixed.setTo(-16, r.disparity <= 0);
    cv::filterSpeckles(fixed, -16, o.speckle_window, o.speckle_range * 16.0);
    const cv::Mat removed = fixed < 0;
    r.disparity.setTo(0, removed);
    r.confidence.setTo(0, removed);
  }
  if (o.fill) fill_holes_with_background(r.disparity);
  return r;
}

void tri_sgm_median(cv::Mat& disparity, const cv::Mat& left_grey, const TriSgmOptions& o) {
  if (o.median == 0) return;
  if (o.median_sigma == 0) {
    median_filter_disparity(disparity, o.median);
    return;
  }
  const cv::Mat edges = window_span(disparity, o.median / 2) > o.median_span;
  cv::Mat plain = disparity.clone();
  median_filter_disparity(plain, 3);
  disparity = weighted_median_exact(
      disparity, left_grey, WeightedMedianOptions{o.median / 2, o.median_sigma}, o.threads, edges);
  plain.copyTo(disparity, edges == 0);
}

void median_filter_disparity(cv::Mat& disparity, int k) {
  CV_Assert(disparity.type() == CV_32FC1 && (k == 3 || k == 5));
  cv::Mat m;
  cv::medianBlur(disparity, m, k);
  m.copyTo(disparity, (disparity > 0) & (m > 0));
}

}  // namespace tristereo
