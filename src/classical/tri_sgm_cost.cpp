#include "classical/tri_sgm.h"

// tri-sgm's matching cost: the grey and census images (or the learned features), the
// Birchfield-Tomasi intensity and gradient terms, the narrow pair's costs interpolated onto the
// wide axis and combined with the wide pair's, row by row; the census distances' one CPU dispatch
// point.

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "classical/pair_rows.h"
#include "core/error.h"
#include "core/parallel.h"

namespace tristereo {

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

// The distance of a (twice a value) to the interval [lo, hi], symmetric as Birchfield-Tomasi's,
// halved and rounded.
inline int bt_distance(int va, int loa, int hia, int vb, int lob, int hib) {
  const int ab = std::max({0, va - hib, lob - va}), ba = std::max({0, vb - hia, loa - vb});
  return (std::min(ab, ba) + 1) >> 1;
}

}  // namespace

BtRow::BtRow(const uint8_t* r, int w) : value(w), lo(w), hi(w) {
  for (int x = 0; x < w; ++x) {
    const BtInterval i = bt_interval(r, x, w);
    value[x] = i.value;
    lo[x] = i.lo;
    hi[x] = i.hi;
  }
}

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

// The terms that are on, added to out[x] for x >= start.
inline __attribute__((always_inline)) void add_terms(const RowTerms& lt, const RowTerms& ot,
                                                     const TermWeights& tw, int start, int w,
                                                     int shift, int16_t* __restrict out) {
  if (tw.intensity16 > 0) {
    add_term(lt.intensity, ot.intensity, tw.intensity16, tw.intensity_cap, start, w, shift, out);
  }
  if (tw.gradient16 > 0) {
    add_term(lt.gradient, ot.gradient, tw.gradient16, tw.gradient_cap, start, w, shift, out);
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
  add_terms(lt, ot, tw, start, w, shift, out);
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

// The learned cost's row (shifted_distances' layout): learned_pair_cost of the similarity of
// the Left features at x and the other view's at x - shift (1000 where that leaves the image),
// plus the terms that are on. `sim` is w floats of scratch.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void
learned_distances(const float* __restrict left, const float* __restrict other, int channels,
                  float scale, const RowTerms& lt, const RowTerms& ot, const TermWeights& tw, int w,
                  int shift, float* __restrict sim, int16_t* __restrict out) {
  const int start = std::min(shift, w);
  for (int x = 0; x < start; ++x) out[x] = 1000;
  std::fill(sim + start, sim + w, 0.0f);
  for (int c = 0; c < channels; ++c) {
    const float* __restrict a = left + size_t(c) * w;
    const float* __restrict b = other + size_t(c) * w - shift;
    for (int x = start; x < w; ++x) sim[x] += a[x] * b[x];
  }
  for (int x = start; x < w; ++x) out[x] = static_cast<int16_t>(learned_pair_cost(sim[x], scale));
  add_terms(lt, ot, tw, start, w, shift, out);
}

// The census distance weighted (1/16) onto the learned cost (TriSgmOptions::census_weight).
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void add_census(
    const uint64_t* __restrict left, const uint64_t* __restrict other, int weight16, int w,
    int shift, int16_t* __restrict out) {
  for (int x = std::min(shift, w); x < w; ++x) {
    out[x] = static_cast<int16_t>(
        pair_cost(out[x], __builtin_popcountll(left[x] ^ other[x - shift]), weight16, 63));
  }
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

}  // namespace

void pair_row_costs(const PairRow& p, int shift, float* scratch, int16_t* out) {
  static const RowTerms kNone{BtRow(nullptr, 0), BtRow(nullptr, 0)};
  const RowTerms& lt = p.terms_ref ? *p.terms_ref : kNone;
  const RowTerms& ot = p.terms_other ? *p.terms_other : kNone;
  if (p.features_ref) {
    learned_distances(p.features_ref, p.features_other, p.channels, p.scale, lt, ot, p.weights,
                      p.width, shift, scratch, out);
    if (p.census_ref && p.census16 > 0) {
      add_census(p.census_ref, p.census_other, p.census16, p.width, shift, out);
    }
  } else {
    shifted_distances(p.census_ref, p.census_other, lt, ot, p.weights, p.width, shift, out);
  }
}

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

Volume<uint8_t> tri_sgm_cost(const TriSgmImages& im, const TriSgmOptions& o) {
  o.validate();
  const bool wide = o.views != TriSgmViews::kNarrow, narrow = o.views != TriSgmViews::kWide;
  const int h = im.left.rows, w = im.left.cols, dn = o.maxdisp;
  if (im.right.size() != im.left.size() || (narrow && im.middle.size() != im.left.size())) {
    throw Error("tri-sgm: the views differ in size");
  }
  // Each view's census, or its learned features.
  const bool learned = o.cost == TriSgmCost::kLearned;
  const int census16 =
      learned ? static_cast<int>(std::lround(16 * o.census_weight_for(o.views))) : 16;
  const auto census = [&](const cv::Mat& v, bool used) {
    return used && census16 > 0 ? census_transform(v) : CensusImage{};
  };
  const auto features = [&](const cv::Mat& v, bool used) {
    return used && learned ? cost_features(*o.cost_network, v, o.threads) : CostFeatures{};
  };
  const CensusImage cl = census(im.left, true), cr = census(im.right, wide),
                    cm = census(im.middle, narrow);
  const CostFeatures fl = features(im.left, true), fr = features(im.right, wide),
                     fm = features(im.middle, narrow);
  const float scale = static_cast<float>(o.scale_for(o.views));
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
    std::vector<float> sim(learned ? w : 0);
    // One pair's costs at a whole shift: census or learned, the terms added.
    const auto distances = [&](const CensusImage& co, const CostFeatures& fo, const RowTerms& lt,
                               const RowTerms& ot, int shift, int16_t* out) {
      PairRow p;
      if (census16 > 0) {
        p.census_ref = &cl.bits[size_t(y) * w];
        p.census_other = &co.bits[size_t(y) * w];
      }
      p.census16 = census16;
      if (learned) {
        p.features_ref = fl.row(y);
        p.features_other = fo.row(y);
        p.channels = fl.channels;
        p.scale = scale;
      }
      p.terms_ref = &lt;
      p.terms_other = &ot;
      p.weights = tw;
      p.width = w;
      pair_row_costs(p, shift, sim.data(), out);
    };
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
        distances(cm, fm, lt, mt, k, &hn[size_t(k) * w]);
      }
    }
    const RowTerms rt =
        wide ? row_terms(im.right, gr) : RowTerms{BtRow(nullptr, 0), BtRow(nullptr, 0)};
    for (int d = 0; d < dn; ++d) {
      if (wide) distances(cr, fr, lt, rt, d, hw.data());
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

const char* tri_sgm_census_kernel() {
  if (has_vector_popcount()) return "AVX-512 VPOPCNTDQ";
  return __builtin_cpu_supports("avx2") ? "AVX2" : "x86-64";
}

}  // namespace tristereo
