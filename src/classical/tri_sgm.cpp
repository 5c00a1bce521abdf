#include "classical/tri_sgm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "classical/sgbm.h"
#include "classical/weighted_median.h"
#include "classical/window_range.h"
#include "core/error.h"
#include "core/parallel.h"

namespace tristereo {

TriSgmViews parse_tri_sgm_views(const std::string& name) {
  if (name == "both") return TriSgmViews::kBoth;
  if (name == "wide") return TriSgmViews::kWide;
  if (name == "narrow") return TriSgmViews::kNarrow;
  throw Error("tri-sgm views '" + name + "': expected both, wide or narrow");
}

const char* tri_sgm_views_name(TriSgmViews views) {
  switch (views) {
    case TriSgmViews::kWide:
      return "wide";
    case TriSgmViews::kNarrow:
      return "narrow";
    default:
      return "both";
  }
}

void TriSgmOptions::validate() const {
  auto fail = [](const std::string& what) { throw Error("tri-sgm: " + what); };
  if (maxdisp < 2 || maxdisp > 1024) fail("maxdisp must be in 2..1024");
  if (!(ratio >= 1)) fail("the baseline ratio must be at least 1");
  if (p1 < 0 || p2 < p1 || p2 > 2000) fail("need 0 <= P1 <= P2 <= 2000");
  if (p2_gradient < 1) fail("p2_gradient must be positive");
  if (occlusion_penalty < 0) fail("the occlusion penalty must not be negative");
  if (!(intensity_weight >= 0 && intensity_weight <= 16))
    fail("intensity_weight must be in [0, 16]");
  if (intensity_cap < 1 || intensity_cap > 255) fail("intensity_cap must be in 1..255");
  if (!(gradient_weight >= 0 && gradient_weight <= 16)) fail("gradient_weight must be in [0, 16]");
  if (gradient_cap < 1 || gradient_cap > 255) fail("gradient_cap must be in 1..255");
  if (!(uniqueness >= 0 && uniqueness < 1)) fail("uniqueness must be in [0, 1)");
  if (speckle_window < 0 || !(speckle_range >= 0)) fail("speckle settings must not be negative");
  if (!(median_sigma == 0 || (median_sigma >= WeightedMedianOptions::kMinSigma &&
                              median_sigma <= WeightedMedianOptions::kMaxSigma))) {
    fail(fmt::format("median_sigma must be 0 (plain median) or in [{}, {}]",
                     WeightedMedianOptions::kMinSigma, WeightedMedianOptions::kMaxSigma));
  }
  if (!(median_span >= 0)) fail("median_span must not be negative");
  if (median_sigma == 0 && median != 0 && median != 3 && median != 5) {
    fail("median must be 0 (off), 3 or 5 for the plain median");
  }
  if (median_sigma > 0 && median != 0 && (median < 3 || median > 15 || median % 2 == 0)) {
    fail("median must be 0 (off) or odd in 3..15 for the weighted median");
  }
  if (threads < 1) fail("threads must be at least 1");
}

TriSgmImages tri_sgm_images(const cv::Mat& left, const cv::Mat& middle, const cv::Mat& right) {
  auto grey = [](const cv::Mat& m) {
    if (m.empty()) return cv::Mat();
    cv::Mat g = m;
    if (g.channels() == 3) cv::cvtColor(g, g, cv::COLOR_RGB2GRAY);
    if (g.depth() != CV_8U) g.convertTo(g, CV_8U, g.depth() == CV_32F ? 255.0 : 1.0);
    return g;
  };
  return {grey(left), grey(middle), grey(right)};
}

cv::Mat horizontal_gradient(const cv::Mat& grey) {
  cv::Mat sobel, out;
  cv::Sobel(grey, sobel, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  sobel = cv::max(cv::min(sobel, 63), -63);
  sobel.convertTo(out, CV_8U, 1, 63);
  return out;
}

namespace {

// One neighbour's bit for a row of pixels: shift the bits so far, add neighbour < centre.
__attribute__((target_clones("avx2", "default"))) void census_bit(uint64_t* bits,
                                                                  const uint8_t* neighbour,
                                                                  const uint8_t* centre, int n) {
  for (int x = 0; x < n; ++x) {
    bits[x] = (bits[x] << 1) | static_cast<uint64_t>(neighbour[x] < centre[x]);
  }
}

}  // namespace

CensusImage census_transform(const cv::Mat& grey) {
  CV_Assert(grey.type() == CV_8UC1);
  constexpr int rx = 4, ry = 3;
  CensusImage c;
  c.height = grey.rows;
  c.width = grey.cols;
  c.bits.assign(size_t(c.height) * c.width, 0);
  cv::Mat padded;
  cv::copyMakeBorder(grey, padded, ry, ry, rx, rx, cv::BORDER_REPLICATE);
  // Neighbour by neighbour over whole rows (row-major order, the first one the highest bit), so
  // that the inner loop runs over contiguous x.
  for (int y = 0; y < c.height; ++y) {
    uint64_t* bits = c.bits.data() + size_t(y) * c.width;
    const uint8_t* centre = padded.ptr<uint8_t>(y + ry) + rx;
    for (int dy = -ry; dy <= ry; ++dy) {
      for (int dx = -rx; dx <= rx; ++dx) {
        if (dx == 0 && dy == 0) continue;
        census_bit(bits, padded.ptr<uint8_t>(y + ry + dy) + rx + dx, centre, c.width);
      }
    }
  }
  return c;
}

namespace {

// Birchfield-Tomasi's interval of pixel x of a row, in integers: twice its value, and the
// smallest and largest of twice its half-pixel interpolants (the value itself included).
struct BtInterval {
  int16_t value, lo, hi;
};
inline BtInterval bt_interval(const uint8_t* r, int x, int w) {
  const int v = 2 * r[x];
  const int left = x > 0 ? r[x] + r[x - 1] : v, right = x + 1 < w ? r[x] + r[x + 1] : v;
  return {static_cast<int16_t>(v), static_cast<int16_t>(std::min({v, left, right})),
          static_cast<int16_t>(std::max({v, left, right}))};
}

// A row's intervals, as arrays that the cost kernel reads contiguously; empty for a null row.
struct BtRow {
  std::vector<int16_t> value, lo, hi;
  BtRow(const uint8_t* r, int w) : value(w), lo(w), hi(w) {
    for (int x = 0; x < w; ++x) {
      const BtInterval i = bt_interval(r, x, w);
      value[x] = i.value;
      lo[x] = i.lo;
      hi[x] = i.hi;
    }
  }
};

// The distance of a (twice a value) to the interval [lo, hi], symmetric as Birchfield-Tomasi's,
// halved and rounded.
inline int bt_distance(int va, int loa, int hia, int vb, int lob, int hib) {
  const int ab = std::max({0, va - hib, lob - va}), ba = std::max({0, vb - hia, loa - vb});
  return (std::min(ab, ba) + 1) >> 1;
}

}  // namespace

int birchfield_tomasi(const uint8_t* a, int xa, int wa, const uint8_t* b, int xb, int wb) {
  const BtInterval ia = bt_interval(a, xa, wa), ib = bt_interval(b, xb, wb);
  return bt_distance(ia.value, ia.lo, ia.hi, ib.value, ib.lo, ib.hi);
}

CubicWeights cubic_weights(int f) {
  const double t = f / 256.0, t2 = t * t, t3 = t2 * t;
  const auto q = [](double v) { return static_cast<int>(std::lround(v * 1024)); };
  CubicWeights w{q((-t3 + 2 * t2 - t) / 2), 0, q((-3 * t3 + 4 * t2 + t) / 2), q((t3 - t2) / 2)};
  w.a = 1024 - w.m - w.b - w.c;
  return w;
}

int combine_pair_costs(int wide, int narrow, TriSgmViews views, int occlusion_penalty) {
  constexpr int kOutside = 126;
  // Outside the image a pair counts as far worse than any match.
  const int w = wide < 0 ? 1000 : wide, n = narrow < 0 ? 1000 : narrow;
  switch (views) {
    case TriSgmViews::kWide:
      return std::min(2 * w, kOutside);
    case TriSgmViews::kNarrow:
      return std::min(2 * n, kOutside);
    default:
      // A pair far worse than the other (or outside) is taken as occluded there, as
      // multi-baseline methods do: the better pair alone, with a penalty.
      return std::min({w + n, 2 * std::min(w, n) + occlusion_penalty, kOutside});
  }
}

namespace {

// The Birchfield-Tomasi terms beside census: the grey values' and the horizontal gradient's
// intervals of one view's row (empty where the term is off), and each term's weight (1/16) and cap.
struct RowTerms {
  BtRow intensity, gradient;
};
struct TermWeights {
  int intensity16, intensity_cap, gradient16, gradient_cap;
};

// out[x] = pair_cost(out[x], BT of a at x and b at x - shift, ...) for x >= start.
inline __attribute__((always_inline)) void add_term(const BtRow& a, const BtRow& b, int weight16,
                                                    int cap, int start, int w, int shift,
                                                    int16_t* __restrict out) {
  const int16_t *av = a.value.data(), *al = a.lo.data(), *ah = a.hi.data();
  const int16_t *bv = b.value.data() - shift, *bl = b.lo.data() - shift, *bh = b.hi.data() - shift;
  for (int x = start; x < w; ++x) {
    const int bt = bt_distance(av[x], al[x], ah[x], bv[x], bl[x], bh[x]);
    out[x] = static_cast<int16_t>(pair_cost(out[x], bt, weight16, cap));
  }
}

// Row-wise (shift-major) layout, so that every inner loop runs over contiguous x:
// out[x] = pair cost of L(x) against the other view at x - shift (1000 where that leaves the
// image): the census distance, plus the terms that are on.
inline __attribute__((always_inline)) void shifted_distances_body(
    const uint64_t* __restrict left, const uint64_t* __restrict other, const RowTerms& lt,
    const RowTerms& ot, const TermWeights& tw, int w, int shift, int16_t* __restrict out) {
  const int start = std::min(shift, w);
  for (int x = 0; x < start; ++x) out[x] = 1000;
  for (int x = start; x < w; ++x) {
    out[x] = static_cast<int16_t>(__builtin_popcountll(left[x] ^ other[x - shift]));
  }
  if (tw.intensity16 > 0) {
    add_term(lt.intensity, ot.intensity, tw.intensity16, tw.intensity_cap, start, w, shift, out);
  }
  if (tw.gradient16 > 0) {
    add_term(lt.gradient, ot.gradient, tw.gradient16, tw.gradient_cap, start, w, shift, out);
  }
}

__attribute__((target("arch=x86-64-v4,avx512vpopcntdq"))) void shifted_distances_vpopcnt(
    const uint64_t* __restrict left, const uint64_t* __restrict other, const RowTerms& lt,
    const RowTerms& ot, const TermWeights& tw, int w, int shift, int16_t* __restrict out) {
  shifted_distances_body(left, other, lt, ot, tw, w, shift, out);
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void shifted_distances_clones(
    const uint64_t* __restrict left, const uint64_t* __restrict other, const RowTerms& lt,
    const RowTerms& ot, const TermWeights& tw, int w, int shift, int16_t* __restrict out) {
  shifted_distances_body(left, other, lt, ot, tw, w, shift, out);
}

// The one dispatch point of the census distances: AVX-512's vector popcount (Ice Lake, Zen 4)
// counts eight at once, which the compiler's target clones (GCC 12) cannot ask for.
bool has_vector_popcount() {
  static const bool vpopcnt = __builtin_cpu_supports("avx512vpopcntdq") &&
                              __builtin_cpu_supports("avx512bw") &&
                              __builtin_cpu_supports("avx512vl");
  return vpopcnt;
}

void shifted_distances(const uint64_t* left, const uint64_t* other, const RowTerms& lt,
                       const RowTerms& ot, const TermWeights& tw, int w, int shift, int16_t* out) {
  if (has_vector_popcount())
    return shifted_distances_vpopcnt(left, other, lt, ot, tw, w, shift, out);
  shifted_distances_clones(left, other, lt, ot, tw, w, shift, out);
}

// combine_pair_costs at one d for a whole row, the narrow distances at shifts k0 - 1 .. k0 + 2
// interpolated as interpolate_cost does with fraction f. Written without branches, in int lanes
// and with `views` fixed, so that it vectorises (the generic loop did not: it took 30 % of
// tri-sgm's time).
template <TriSgmViews kViews>
inline __attribute__((always_inline)) void combine_row(const int16_t* __restrict wide,
                                                       const int16_t* const* __restrict narrow,
                                                       int f, const CubicWeights& cw, int w,
                                                       int penalty, uint8_t* __restrict out) {
  const int16_t *nm = narrow[0], *na = narrow[1], *nb = narrow[2], *nc = narrow[3];
  const int wm = cw.m, wa = cw.a, wb = cw.b, wc = cw.c, g = 256 - f;
  // At f = 0 the estimate is a's alone (both interpolations give a exactly): b may leave.
  const int b_outside = f > 0 ? 1000 : 0x7fff;
  for (int x = 0; x < w; ++x) {
    const int m = nm[x], a = na[x], b = nb[x], c = nc[x];
    const int linear = (a * g + b * f + 128) >> 8;
    const int cubic = std::clamp((m * wm + a * wa + b * wb + c * wc + 512) >> 10, 0, 63);
    int n = (m >= 1000) | (c >= 1000) ? linear : cubic;
    n = (a >= 1000) | (b >= b_outside) ? 1000 : n;
    const int wd = wide[x];
    int cost;
    if constexpr (kViews == TriSgmViews::kWide) {
      cost = 2 * wd;
    } else if constexpr (kViews == TriSgmViews::kNarrow) {
      cost = 2 * n;
    } else {
      cost = std::min(wd + n, 2 * std::min(wd, n) + penalty);
    }
    out[x] = static_cast<uint8_t>(std::min(cost, 126));
  }
}

__attribute__((target_clones("avx2", "default"))) void combine_shift(
    const int16_t* __restrict wide, const int16_t* const* __restrict narrow, int f,
    const CubicWeights& cw, int w, TriSgmViews views, int penalty, uint8_t* __restrict out) {
  switch (views) {
    case TriSgmViews::kWide:
      return combine_row<TriSgmViews::kWide>(wide, narrow, f, cw, w, penalty, out);
    case TriSgmViews::kNarrow:
      return combine_row<TriSgmViews::kNarrow>(wide, narrow, f, cw, w, penalty, out);
    default:
      return combine_row<TriSgmViews::kBoth>(wide, narrow, f, cw, w, penalty, out);
  }
}

// rows (dn x w, d-major) into the volume's row (w x dn, d fastest), in cache-sized blocks.
void transpose_into(const uint8_t* rows, int dn, int w, uint8_t* out) {
  constexpr int kBlock = 32;
  for (int x0 = 0; x0 < w; x0 += kBlock) {
    for (int d0 = 0; d0 < dn; d0 += kBlock) {
      const int x1 = std::min(w, x0 + kBlock), d1 = std::min(dn, d0 + kBlock);
      for (int x = x0; x < x1; ++x)
        for (int d = d0; d < d1; ++d) out[size_t(x) * dn + d] = rows[size_t(d) * w + x];
    }
  }
}

}  // namespace

Volume<uint8_t> tri_sgm_cost(const TriSgmImages& im, const TriSgmOptions& o) {
  o.validate();
  const bool wide = o.views != TriSgmViews::kNarrow, narrow = o.views != TriSgmViews::kWide;
  const int h = im.left.rows, w = im.left.cols, dn = o.maxdisp;
  if (im.right.size() != im.left.size() || (narrow && im.middle.size() != im.left.size())) {
    throw Error("tri-sgm: the views differ in size");
  }
  const CensusImage cl = census_transform(im.left);
  const CensusImage cr = wide ? census_transform(im.right) : CensusImage{};
  const CensusImage cm = narrow ? census_transform(im.middle) : CensusImage{};
  // The narrow pair at d / r: integer shift k0 and interpolation weight (1/256) per d.
  std::vector<int> k0(dn), frac(dn);
  for (int d = 0; d < dn; ++d) {
    const double q = d / o.ratio;
    k0[d] = static_cast<int>(std::floor(q));
    frac[d] = static_cast<int>(std::lround((q - k0[d]) * 256));
    if (frac[d] == 256) ++k0[d], frac[d] = 0;
  }
  const int shifts = k0[dn - 1] + 3;  // the cubic reads up to k0 + 2
  std::vector<CubicWeights> weights(dn);
  for (int d = 0; d < dn; ++d) weights[d] = cubic_weights(frac[d]);
  const TermWeights tw{static_cast<int>(std::lround(16 * o.intensity_weight)), o.intensity_cap,
                       static_cast<int>(std::lround(16 * o.gradient_weight)), o.gradient_cap};
  // The gradient images, only where that term is on.
  const auto gradient = [&](const cv::Mat& view) {
    return tw.gradient16 > 0 && !view.empty() ? horizontal_gradient(view) : cv::Mat();
  };
  const cv::Mat gl = gradient(im.left), gm = narrow ? gradient(im.middle) : cv::Mat(),
                gr = wide ? gradient(im.right) : cv::Mat();
  Volume<uint8_t> cost(h, w, dn, /*zeroed=*/false);  // every cell is written below
  const std::vector<int16_t> outside(w, 1000);
  parallel_for(h, o.threads, [&](int64_t yy) {
    const int y = static_cast<int>(yy);
    const uint64_t* l = &cl.bits[size_t(y) * w];
    // The terms' intervals, only where they are on.
    const auto row_terms = [&](const cv::Mat& view, const cv::Mat& grad) {
      RowTerms t{BtRow(nullptr, 0), BtRow(nullptr, 0)};
      if (tw.intensity16 > 0) t.intensity = BtRow(view.ptr<uint8_t>(y), w);
      if (tw.gradient16 > 0) t.gradient = BtRow(grad.ptr<uint8_t>(y), w);
      return t;
    };
    const RowTerms lt = row_terms(im.left, gl);
    std::vector<int16_t> hn(size_t(shifts) * w), hw(w);
    std::vector<uint8_t> rows(size_t(dn) * w);
    if (narrow) {
      const RowTerms mt = row_terms(im.middle, gm);
      for (int k = 0; k < shifts; ++k) {
        shifted_distances(l, &cm.bits[size_t(y) * w], lt, mt, tw, w, k, &hn[size_t(k) * w]);
      }
    }
    const RowTerms rt =
        wide ? row_terms(im.right, gr) : RowTerms{BtRow(nullptr, 0), BtRow(nullptr, 0)};
    for (int d = 0; d < dn; ++d) {
      if (wide) shifted_distances(l, &cr.bits[size_t(y) * w], lt, rt, tw, w, d, hw.data());
      const int16_t* rows4[4];
      for (int i = 0; i < 4; ++i) {
        const int k = std::max(0, k0[d] - 1 + i);
        rows4[i] = narrow ? &hn[size_t(k) * w] : outside.data();
      }
      combine_shift(wide ? hw.data() : outside.data(), rows4, frac[d], weights[d], w, o.views,
                    o.occlusion_penalty, &rows[size_t(d) * w]);
    }
    transpose_into(rows.data(), dn, w, cost.at(y, 0));
  });
  return cost;
}

namespace {

constexpr int16_t kBig = 0x3fff;  // a path cost no real one reaches (<= 126 + P2)

int adapted_p2(const TriSgmOptions& o, int intensity_step) {
  return std::max(o.p1 + 1, o.p2 * o.p2_gradient / (o.p2_gradient + std::abs(intensity_step)));
}

// ---- the reference: each of the 8 paths walked on its own, plain loops ----

Volume<uint16_t> aggregate_reference(const Volume<uint8_t>& cost, const cv::Mat& grey,
                                     const TriSgmOptions& o) {
  const int h = cost.height, w = cost.width, dn = cost.depth;
  Volume<uint16_t> sum(h, w, dn);
  const int dirs[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  Volume<int> path(h, w, dn);
  for (const auto& dir : dirs) {
    const int dx = dir[0], dy = dir[1];
    for (int i = 0; i < h; ++i) {
      const int y = dy >= 0 ? i : h - 1 - i;
      for (int j = 0; j < w; ++j) {
        const int x = dx >= 0 ? j : w - 1 - j;
        const int px = x - dx, py = y - dy;
        int* out = path.at(y, x);
        const uint8_t* c = cost.at(y, x);
        if (px < 0 || px >= w || py < 0 || py >= h) {
          for (int d = 0; d < dn; ++d) out[d] = c[d];
        } else {
          const int* prev = path.at(py, px);
          const int pmin = *std::min_element(prev, prev + dn);
          const int p2 = adapted_p2(o, grey.at<uint8_t>(y, x) - grey.at<uint8_t>(py, px));
          for (int d = 0; d < dn; ++d) {
            int best = std::min(prev[d], pmin + p2);
            if (d > 0) best = std::min(best, prev[d - 1] + o.p1);
            if (d + 1 < dn) best = std::min(best, prev[d + 1] + o.p1);
            out[d] = c[d] + best - pmin;
          }
        }
        uint16_t* s = sum.at(y, x);
        for (int d = 0; d < dn; ++d) s[d] = static_cast<uint16_t>(s[d] + out[d]);
      }
    }
  }
  return sum;
}

// ---- the fast path: 4 paths per sweep, rows of int16 with sentinels, two sweeps in parallel ----

// One pixel of one path: out[1..D] from prev[1..D] (index 0 and D + 1 hold kBig), added into
// the sum (or, kAssign, written there: the first path of a pixel, so that the sums need no
// zeroing). Returns the minimum of out. Written for the compiler to vectorise over d.
template <bool kAssign>
inline __attribute__((always_inline)) int16_t path_step_row(const uint8_t* __restrict c,
                                                            const int16_t* __restrict prev,
                                                            int16_t pmin, int16_t p1, int16_t p2,
                                                            int16_t* __restrict out,
                                                            uint16_t* __restrict sum, int dn) {
  const int16_t jump = static_cast<int16_t>(pmin + p2);
  int16_t m = kBig;
  for (int d = 1; d <= dn; ++d) {
    int16_t v = std::min<int16_t>(prev[d], jump);
    v = std::min<int16_t>(v, static_cast<int16_t>(prev[d - 1] + p1));
    v = std::min<int16_t>(v, static_cast<int16_t>(prev[d + 1] + p1));
    const int16_t r = static_cast<int16_t>(c[d - 1] + v - pmin);
    out[d] = r;
    if constexpr (kAssign) {
      sum[d - 1] = static_cast<uint16_t>(r);
    } else {
      sum[d - 1] = static_cast<uint16_t>(sum[d - 1] + r);
    }
    m = std::min(m, r);
  }
  return m;
}

__attribute__((target_clones("avx2", "default"))) int16_t path_step(
    const uint8_t* __restrict c, const int16_t* __restrict prev, int16_t pmin, int16_t p1,
    int16_t p2, int16_t* __restrict out, uint16_t* __restrict sum, int dn, bool assign) {
  return assign ? path_step_row<true>(c, prev, pmin, p1, p2, out, sum, dn)
                : path_step_row<false>(c, prev, pmin, p1, p2, out, sum, dn);
}

// A path's first pixel: its cost alone (added into the sum, or written there: `assign`).
int16_t path_start(const uint8_t* c, int16_t* out, uint16_t* sum, int dn, bool assign) {
  int16_t m = kBig;
  for (int d = 0; d < dn; ++d) {
    out[d + 1] = c[d];
    sum[d] = static_cast<uint16_t>((assign ? 0 : sum[d]) + c[d]);
    m = std::min<int16_t>(m, c[d]);
  }
  return m;
}

// The 4 paths whose predecessor lies before the pixel in the sweep's order: forward (top-down,
// left to right) or backward (bottom-up, right to left), added into `sum`, or written into it
// where `assign` (then `sum` may start uninitialised).
void sweep(const Volume<uint8_t>& cost, const cv::Mat& grey, const TriSgmOptions& o, bool forward,
           bool assign, Volume<uint16_t>& sum) {
  const int h = cost.height, w = cost.width, dn = cost.depth, stride = dn + 2;
  const int step = forward ? 1 : -1;
  // Row buffers per path (the along-row path needs only the previous pixel), and their minima.
  const size_t row_size = size_t(3) * w * stride, min_size = size_t(3) * w;
  std::vector<int16_t> rows(2 * row_size, kBig), minima(2 * min_size, 0);
  int16_t *prev_rows = rows.data(), *cur_rows = rows.data() + row_size;
  int16_t *prev_min = minima.data(), *cur_min = minima.data() + min_size;
  std::vector<int16_t> along(2 * size_t(stride), kBig);
  const int16_t p1 = static_cast<int16_t>(o.p1);
  for (int i = 0; i < h; ++i) {
    const int y = forward ? i : h - 1 - i, py = y - step;
    int16_t along_min = 0;
    for (int j = 0; j < w; ++j) {
      const int x = forward ? j : w - 1 - j;
      const uint8_t* c = cost.at(y, x);
      const uint8_t g = grey.at<uint8_t>(y, x);
      uint16_t* s = sum.at(y, x);
      // Along the row: predecessor x - step.
      int16_t* a_out = along.data() + (j % 2) * stride;
      const int16_t* a_prev = along.data() + ((j + 1) % 2) * stride;
      // The pixel's first path: it writes the sum where `assign`.
      if (j == 0) {
        along_min = path_start(c, a_out, s, dn, assign);
      } else {
        const int p2 = adapted_p2(o, g - grey.at<uint8_t>(y, x - step));
        along_min =
            path_step(c, a_prev, along_min, p1, static_cast<int16_t>(p2), a_out, s, dn, assign);
      }
      // From the previous row: predecessors x - step, x, x + step (k = 0, 1, 2).
      for (int k = 0; k < 3; ++k) {
        const int px = x - step * (1 - k);
        int16_t* out = cur_rows + (size_t(k) * w + x) * stride;
        if (i == 0 || px < 0 || px >= w) {
          cur_min[size_t(k) * w + x] = path_start(c, out, s, dn, false);
        } else {
          const int16_t* prev = prev_rows + (size_t(k) * w + px) * stride;
          const int p2 = adapted_p2(o, g - grey.at<uint8_t>(py, px));
          cur_min[size_t(k) * w + x] = path_step(c, prev, prev_min[size_t(k) * w + px], p1,
                                                 static_cast<int16_t>(p2), out, s, dn, false);
        }
      }
    }
    std::swap(prev_rows, cur_rows);
    std::swap(prev_min, cur_min);
  }
}

Volume<uint16_t> aggregate_fast(const Volume<uint8_t>& cost, const cv::Mat& grey,
                                const TriSgmOptions& o) {
  // Not zeroed: each sweep's first path writes its sums.
  Volume<uint16_t> sum(cost.height, cost.width, cost.depth, /*zeroed=*/false);
  if (o.threads < 2) {
    sweep(cost, grey, o, true, true, sum);
    sweep(cost, grey, o, false, false, sum);
    return sum;
  }
  Volume<uint16_t> back(cost.height, cost.width, cost.depth, /*zeroed=*/false);
  std::exception_ptr error;
  std::thread t([&] {
    try {
      sweep(cost, grey, o, false, true, back);
    } catch (...) {
      error = std::current_exception();
    }
  });
  sweep(cost, grey, o, true, true, sum);
  t.join();
  if (error) std::rethrow_exception(error);
  for (size_t i = 0; i < sum.data.size(); ++i) {
    sum.data[i] = static_cast<uint16_t>(sum.data[i] + back.data[i]);
  }
  return sum;
}

}  // namespace

Volume<uint16_t> tri_sgm_aggregate(const Volume<uint8_t>& cost, const cv::Mat& grey,
                                   const TriSgmOptions& o) {
  o.validate();
  if (grey.type() != CV_8UC1 || grey.rows != cost.height || grey.cols != cost.width) {
    throw Error("tri-sgm: the guide image must be 8-bit grey of the cost volume's size");
  }
  return o.kernel == TriSgmKernel::kReference ? aggregate_reference(cost, grey, o)
                                              : aggregate_fast(cost, grey, o);
}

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
  const int h = s.height, w = s.width, dn = s.depth;
  // The other view of the left-right check: R (x - d), or M (x - d / r) when M is matched too.
  const double scale = o.views != TriSgmViews::kWide ? 1.0 / o.ratio : 1.0;
  std::vector<int> offset(dn);
  for (int d = 0; d < dn; ++d) offset[d] = static_cast<int>(std::lround(d * scale));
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
  if (o.fill) fill_invalid_along_rows(r.disparity);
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

TriSgmResult tri_sgm(const cv::Mat& left, const cv::Mat& middle, const cv::Mat& right,
                     const TriSgmOptions& options) {
  TriSgmOptions o = options;
  // A stereo pair has no narrow view.
  if (middle.empty() || middle.data == right.data) o.views = TriSgmViews::kWide;
  const TriSgmImages im =
      tri_sgm_images(left, o.views == TriSgmViews::kWide ? cv::Mat() : middle, right);
  const Volume<uint8_t> cost = tri_sgm_cost(im, o);
  return tri_sgm_select(tri_sgm_aggregate(cost, im.left, o), im.left, o);
}

const char* tri_sgm_census_kernel() {
  if (has_vector_popcount()) return "AVX-512 VPOPCNTDQ";
  return __builtin_cpu_supports("avx2") ? "AVX2" : "x86-64";
}

}  // namespace tristereo
