#include "classical/multi_view.h"

// The multi-view cost: each view's pair costs at whole shifts, computed in the view's own frame
// (the descriptors transposed for a vertical view, mirrored for one left of or above the
// reference) and stored in the reference's; then, row by row, every view's cost interpolated
// onto the reference's disparity and the views combined by the occlusion-aware rule.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "classical/hole_fill.h"
#include "classical/pair_rows.h"
#include "core/error.h"
#include "core/image_limits.h"
#include "core/parallel.h"

namespace tristereo {

ViewAxis parse_view_axis(const std::string& name) {
  if (name == "horizontal") return ViewAxis::kHorizontal;
  if (name == "vertical") return ViewAxis::kVertical;
  throw Error("view axis '" + name + "': expected horizontal or vertical");
}

const char* view_axis_name(ViewAxis axis) {
  return axis == ViewAxis::kVertical ? "vertical" : "horizontal";
}

void check_matched_views(const std::vector<MatchedView>& views, cv::Size size) {
  if (views.empty()) throw Error("multi-view tri-sgm: no view to match against the reference");
  for (size_t i = 0; i < views.size(); ++i) {
    const MatchedView& v = views[i];
    const std::string name = fmt::format("multi-view tri-sgm: view {}", i + 1);
    if (v.image.empty()) throw Error(name + ": the image is empty");
    if (v.image.size() != size) {
      throw Error(fmt::format("{}: {}x{} pixels, the reference has {}x{}", name, v.image.cols,
                              v.image.rows, size.width, size.height));
    }
    if (!std::isfinite(v.share) || v.share == 0 || std::abs(v.share) > 64) {
      throw Error(
          fmt::format("{}: its share of the disparity must be non-zero and within +-64, "
                      "got {:g}",
                      name, v.share));
    }
    for (size_t j = 0; j < i; ++j) {
      if (views[j].axis == v.axis && views[j].share == v.share) {
        throw Error(fmt::format("{} lies where view {} lies ({} share {:g})", name, j + 1,
                                view_axis_name(v.axis), v.share));
      }
    }
  }
}

namespace {

constexpr int kOutside = 1000;  // a pair cost where the view's pixel leaves its image

// The best k of m sorted costs: their mean times 2, rounded half up; and the views left out's
// charge, 2 (m - k) penalty / m rounded half up.
inline int mean_of_best(int sum, int k) { return (4 * sum + k) / (2 * k); }
inline int left_out_penalty(int m, int k, int penalty) {
  return (4 * (m - k) * penalty + m) / (2 * m);
}

}  // namespace

int combine_view_costs(std::vector<int> costs, int occlusion_penalty) {
  const int m = static_cast<int>(costs.size());
  CV_Assert(m >= 1);
  for (int& c : costs) c = std::min(c, kOutside);
  std::sort(costs.begin(), costs.end());
  int best = 126, sum = 0;
  for (int k = 1; k <= m; ++k) {
    sum += costs[k - 1];
    best = std::min(best, mean_of_best(sum, k) + left_out_penalty(m, k, occlusion_penalty));
  }
  return best;
}

std::vector<int> combine_axis_costs(const std::vector<int>& horizontal,
                                    const std::vector<int>& vertical) {
  CV_Assert(horizontal.size() == vertical.size());
  // The horizontal axis's best disparity (the first least cost it sees).
  int best = -1;
  for (size_t d = 0; d < horizontal.size(); ++d) {
    if (horizontal[d] >= 0 && (best < 0 || horizontal[d] < horizontal[best])) best = int(d);
  }
  const bool vertical_blind = best >= 0 && vertical[best] < 0;
  std::vector<int> out(horizontal.size());
  for (size_t d = 0; d < out.size(); ++d) {
    const int h = horizontal[d], v = vertical[d];
    if (vertical_blind) {
      out[d] = h < 0 ? 126 : h;
    } else {
      out[d] = h < 0 || v < 0 ? 126 : (h + v + 1) >> 1;
    }
  }
  return out;
}

namespace {

// How a view's frame is made from the reference's: transposed (a vertical view), then mirrored
// left to right (a view left of or above the reference), so that its pixel lies at x - |share| d.
struct Orientation {
  bool transposed = false, mirrored = false;
  int index() const { return (transposed ? 2 : 0) + (mirrored ? 1 : 0); }
};

Orientation orientation_of(const MatchedView& v) {
  return {v.axis == ViewAxis::kVertical, v.share < 0};
}

cv::Mat oriented(const cv::Mat& m, Orientation o) {
  // Never into m's own pixels: a square image's transpose would be written in place.
  cv::Mat t;
  if (o.transposed) {
    cv::transpose(m, t);
  } else {
    t = m;
  }
  if (!o.mirrored) return t;
  cv::Mat out;
  cv::flip(t, out, 1);
  return out;
}

// The reference frame's (y, x) of the oriented frame's (y', x'), whose rows are `width` long.
inline void source_of(Orientation o, int yo, int xo, int width, int& y, int& x) {
  const int xm = o.mirrored ? width - 1 - xo : xo;
  y = o.transposed ? xm : yo;
  x = o.transposed ? yo : xm;
}

CensusImage oriented_census(const CensusImage& c, Orientation o) {
  // 64-bit words as pairs of 32-bit ints: copied, never converted.
  cv::Mat bits(c.height, c.width, CV_32SC2, const_cast<uint64_t*>(c.bits.data()));
  const cv::Mat t = oriented(bits, o);
  CensusImage out;
  out.height = t.rows;
  out.width = t.cols;
  out.bits.resize(size_t(t.rows) * t.cols);
  std::copy(t.ptr<uint64_t>(0), t.ptr<uint64_t>(0) + out.bits.size(), out.bits.begin());
  return out;
}

CostFeatures oriented_features(const CostFeatures& f, Orientation o) {
  CostFeatures out;
  out.channels = f.channels;
  out.height = o.transposed ? f.width : f.height;
  out.width = o.transposed ? f.height : f.width;
  out.data.resize(f.data.size());
  for (int yo = 0; yo < out.height; ++yo) {
    float* row = out.row(yo);
    for (int xo = 0; xo < out.width; ++xo) {
      int y, x;
      source_of(o, yo, xo, out.width, y, x);
      const float* in = f.row(y) + x;
      for (int c = 0; c < f.channels; ++c)
        row[size_t(c) * out.width + xo] = in[size_t(c) * f.width];
    }
  }
  return out;
}

// One view's (or the reference's) descriptors in an oriented frame: census or the learned
// features (computed on the upright image, then oriented: a per-pixel descriptor does not change
// with the frame) and the grey and gradient rows of the Birchfield-Tomasi terms (computed in the
// oriented frame: the gradient along the pair's axis).
struct Descriptors {
  CensusImage census;
  CostFeatures features;
  cv::Mat grey, gradient;
};

// The upright descriptors of a grey image, as the options ask for them.
struct Upright {
  CensusImage census;
  CostFeatures features;
  cv::Mat grey;
};

Upright upright_descriptors(const cv::Mat& grey, bool census, bool learned,
                            const TriSgmOptions& o) {
  Upright u;
  u.grey = grey;
  if (census) u.census = census_transform(grey);
  if (learned) u.features = cost_features(*o.cost_network, grey, o.threads);
  return u;
}

Descriptors oriented_descriptors(const Upright& u, Orientation o, bool gradient) {
  Descriptors d;
  if (!u.census.bits.empty()) d.census = oriented_census(u.census, o);
  if (!u.features.data.empty()) d.features = oriented_features(u.features, o);
  d.grey = oriented(u.grey, o);
  if (gradient) d.gradient = horizontal_gradient(d.grey);
  return d;
}

// A view's pair costs at whole shifts 0 .. shifts - 1, stored in the reference's frame:
// (y * shifts + k) * width + x, 255 where the view's pixel leaves its image.
struct ShiftCosts {
  int width = 0, shifts = 0;
  std::vector<uint8_t> data;
  const uint8_t* row(int y, int k) const {
    return data.data() + (size_t(y) * shifts + std::min(k, shifts - 1)) * width;
  }
};

RowTerms row_terms(const Descriptors& d, const TermWeights& tw, int y) {
  RowTerms t{BtRow(nullptr, 0), BtRow(nullptr, 0)};
  if (tw.intensity16 > 0) t.intensity = BtRow(d.grey.ptr<uint8_t>(y), d.grey.cols);
  if (tw.gradient16 > 0) t.gradient = BtRow(d.gradient.ptr<uint8_t>(y), d.gradient.cols);
  return t;
}

ShiftCosts shift_costs(const Descriptors& ref, const Descriptors& view, Orientation o, int shifts,
                       int census16, float scale, const TermWeights& tw, int threads) {
  const int ho = ref.grey.rows, wo = ref.grey.cols;
  ShiftCosts s;
  s.width = o.transposed ? ho : wo;
  s.shifts = shifts;
  s.data.resize(size_t(ho) * wo * shifts);
  parallel_for(ho, threads, [&](int64_t yy) {
    const int yo = static_cast<int>(yy);
    const RowTerms lt = row_terms(ref, tw, yo), ot = row_terms(view, tw, yo);
    PairRow p;
    if (!ref.census.bits.empty()) {
      p.census_ref = &ref.census.bits[size_t(yo) * wo];
      p.census_other = &view.census.bits[size_t(yo) * wo];
    }
    p.census16 = census16;
    if (!ref.features.data.empty()) {
      p.features_ref = ref.features.row(yo);
      p.features_other = view.features.row(yo);
      p.channels = ref.features.channels;
      p.scale = scale;
    }
    p.terms_ref = &lt;
    p.terms_other = &ot;
    p.weights = tw;
    p.width = wo;
    std::vector<float> sim(p.features_ref ? wo : 0);
    std::vector<int16_t> out(wo);
    for (int k = 0; k < shifts; ++k) {
      pair_row_costs(p, k, sim.data(), out.data());
      for (int xo = 0; xo < wo; ++xo) {
        int y, x;
        source_of(o, yo, xo, wo, y, x);
        s.data[(size_t(y) * shifts + k) * s.width + x] =
            static_cast<uint8_t>(std::min<int>(out[xo], 255));
      }
    }
  });
  return s;
}

// A view's cost at one d for a whole row, from its whole-shift costs at floor(q) - 1 .. floor(q)
// + 2 (q = |share| d) with fraction f: as tri-sgm interpolates the narrow pair (interpolate_cost),
// kOutside where the view's pixel leaves its image.
__attribute__((target_clones("avx2", "default"))) void interpolate_row(
    const uint8_t* __restrict nm, const uint8_t* __restrict na, const uint8_t* __restrict nb,
    const uint8_t* __restrict nc, int f, CubicWeights cw, int w, int16_t* __restrict out) {
  const int g = 256 - f;
  // At f = 0 the cost is a's alone: b may leave the image.
  const int b_outside = f > 0 ? 255 : 256;
  for (int x = 0; x < w; ++x) {
    const int m = nm[x], a = na[x], b = nb[x], c = nc[x];
    const int linear = (a * g + b * f + 128) >> 8;
    const int cubic = std::clamp((m * cw.m + a * cw.a + b * cw.b + c * cw.c + 512) >> 10, 0, 63);
    int n = (m == 255) | (c == 255) ? linear : cubic;
    n = (a == 255) | (b >= b_outside) ? kOutside : n;
    out[x] = static_cast<int16_t>(n);
  }
}

// combine_view_costs for a whole row: the m views' costs (m rows of w, sorted in place per x by
// odd-even transposition, whole rows at a time so that it vectorises) into out.
__attribute__((target_clones("avx2", "default"))) void combine_row(int16_t* __restrict costs, int m,
                                                                   int w, int penalty,
                                                                   int32_t* __restrict sum,
                                                                   uint8_t* __restrict out) {
  for (int pass = 0; pass < m; ++pass) {
    for (int i = pass & 1; i + 1 < m; i += 2) {
      int16_t* __restrict a = costs + size_t(i) * w;
      int16_t* __restrict b = a + w;
      for (int x = 0; x < w; ++x) {
        const int16_t lo = std::min(a[x], b[x]), hi = std::max(a[x], b[x]);
        a[x] = lo;
        b[x] = hi;
      }
    }
  }
  std::fill(sum, sum + w, 0);
  std::fill(out, out + w, uint8_t{126});
  for (int k = 1; k <= m; ++k) {
    const int16_t* __restrict c = costs + size_t(k - 1) * w;
    for (int x = 0; x < w; ++x) sum[x] += c[x];
    // mean_of_best in float lanes: (4 sum + k) / 2k is exact in float (sums stay far below 2^24),
    // and its floor is the integer quotient's (a non-integer quotient is >= 1 / 2k from one).
    const float kf = static_cast<float>(k), denominator = 2.0f * kf;
    const int extra = left_out_penalty(m, k, penalty);
    for (int x = 0; x < w; ++x) {
      const int mean = static_cast<int>((4.0f * static_cast<float>(sum[x]) + kf) / denominator);
      out[x] = static_cast<uint8_t>(std::min<int>(out[x], mean + extra));
    }
  }
}

// An axis's combined costs of a row at one d, kAxisOutside where every view of the axis leaves
// its image (its best view's cost, the sorted first row, is kOutside).
constexpr uint8_t kAxisOutside = 255;
void mark_outside(const int16_t* __restrict best, int w, uint8_t* __restrict axis) {
  for (int x = 0; x < w; ++x) axis[x] = best[x] < kOutside ? axis[x] : kAxisOutside;
}

// combine_axis_costs for a whole row at one d, given where the vertical axis does not see the
// horizontal one's best disparity (`vertical_blind`, 0 or 1).
__attribute__((target_clones("avx2", "default"))) void combine_axes_row(
    const uint8_t* __restrict horizontal, const uint8_t* __restrict vertical,
    const uint8_t* __restrict vertical_blind, int w, uint8_t* __restrict out) {
  for (int x = 0; x < w; ++x) {
    const int h = horizontal[x], v = vertical[x];
    const int both = h == kAxisOutside || v == kAxisOutside ? 126 : (h + v + 1) >> 1;
    const int alone = h == kAxisOutside ? 126 : h;
    out[x] = static_cast<uint8_t>(vertical_blind[x] ? alone : both);
  }
}

// A row's two axes' costs at every d (dn rows of w each, marked by mark_outside) combined into
// `rows` (dn rows of w) by combine_axis_costs.
void combine_axes(const uint8_t* horizontal, const uint8_t* vertical, int dn, int w,
                  uint8_t* rows) {
  // Blind where the vertical axis does not see the horizontal one's best disparity (its first
  // least cost: kAxisOutside is above every cost).
  std::vector<uint8_t> least(w, kAxisOutside), blind(w, 0);
  for (int d = 0; d < dn; ++d) {
    const uint8_t* h = horizontal + size_t(d) * w;
    const uint8_t* v = vertical + size_t(d) * w;
    for (int x = 0; x < w; ++x) {
      const bool better = h[x] < least[x];
      least[x] = better ? h[x] : least[x];
      blind[x] = better ? v[x] == kAxisOutside : blind[x];
    }
  }
  for (int d = 0; d < dn; ++d) {
    combine_axes_row(horizontal + size_t(d) * w, vertical + size_t(d) * w, blind.data(), w,
                     rows + size_t(d) * w);
  }
}

// The views' whole-shift costs and, per view and d, the shift and fraction to interpolate at.
struct ViewCosts {
  ShiftCosts costs;
  std::vector<int> k0, frac;
  std::vector<CubicWeights> weights;
};

std::vector<int> sampled_shifts(double share, int dn, std::vector<int>& frac) {
  std::vector<int> k0(dn);
  frac.assign(dn, 0);
  for (int d = 0; d < dn; ++d) {
    const double q = d * std::abs(share);
    k0[d] = static_cast<int>(std::floor(q));
    frac[d] = static_cast<int>(std::lround((q - k0[d]) * 256));
    if (frac[d] == 256) ++k0[d], frac[d] = 0;
  }
  return k0;
}

// What a pair's cost is made of: census and its weight beside the learned cost, the learned
// cost's scale, the Birchfield-Tomasi terms. The pair's weights where one view is matched, the
// triple's otherwise.
struct CostTerms {
  bool learned;
  int census16;
  float scale;
  TermWeights tw;
};

CostTerms cost_terms(const TriSgmOptions& o, int views) {
  const TriSgmViews kind = views == 1 ? TriSgmViews::kWide : TriSgmViews::kBoth;
  const bool learned = o.cost == TriSgmCost::kLearned;
  return {learned,
          learned ? static_cast<int>(std::lround(16 * o.census_weight_for(kind))) : 16,
          static_cast<float>(o.scale_for(kind)),
          {static_cast<int>(std::lround(16 * o.intensity_weight)), o.intensity_cap,
           static_cast<int>(std::lround(16 * o.gradient_weight)), o.gradient_cap}};
}

// Every view's whole-shift costs, in `order`, with the shifts and fractions each d reads.
std::vector<ViewCosts> all_view_costs(const cv::Mat& reference,
                                      const std::vector<MatchedView>& views,
                                      const std::vector<int>& order, const CostTerms& t,
                                      const TriSgmOptions& o) {
  const bool gradient = t.tw.gradient16 > 0;
  const Upright ref = upright_descriptors(reference, t.census16 > 0, t.learned, o);
  // The reference's descriptors in each frame a view asks for, made once.
  std::array<std::optional<Descriptors>, 4> ref_in;
  std::vector<ViewCosts> vc(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    const MatchedView& v = views[order[i]];
    CV_Assert(v.image.type() == CV_8UC1);
    const Orientation orientation = orientation_of(v);
    auto& r = ref_in[orientation.index()];
    if (!r) r = oriented_descriptors(ref, orientation, gradient);
    const Descriptors view = oriented_descriptors(
        upright_descriptors(v.image, t.census16 > 0, t.learned, o), orientation, gradient);
    ViewCosts& c = vc[i];
    c.k0 = sampled_shifts(v.share, o.maxdisp, c.frac);
    for (const int f : c.frac) c.weights.push_back(cubic_weights(f));
    // The cubic reads up to k0 + 2; a shift of the whole row or more leaves it everywhere.
    const int shifts = std::min(c.k0.back() + 3, r->grey.cols + 1);
    c.costs = shift_costs(*r, view, orientation, shifts, t.census16, t.scale, t.tw, o.threads);
  }
  return vc;
}

// Row y's matching cost (w x dn, d fastest) from the views' costs, the first `horizontal` of them
// on the horizontal axis.
void combine_views(const std::vector<ViewCosts>& vc, int horizontal, int y, int w, int dn,
                   int penalty, uint8_t* out) {
  const int m = static_cast<int>(vc.size());
  const bool two_axes = horizontal > 0 && horizontal < m;
  std::vector<int16_t> c(size_t(m) * w);
  std::vector<int32_t> sum(w);
  // With two axes, every d's axis costs first: whether the vertical axis is blind at a pixel
  // depends on all of them.
  std::vector<uint8_t> rows(size_t(dn) * w), h(two_axes ? size_t(dn) * w : 0),
      v(two_axes ? size_t(dn) * w : 0);
  for (int d = 0; d < dn; ++d) {
    for (int i = 0; i < m; ++i) {
      const ViewCosts& view = vc[i];
      const int k = view.k0[d];
      interpolate_row(view.costs.row(y, std::max(0, k - 1)), view.costs.row(y, k),
                      view.costs.row(y, k + 1), view.costs.row(y, k + 2), view.frac[d],
                      view.weights[d], w, &c[size_t(i) * w]);
    }
    uint8_t* row = &rows[size_t(d) * w];
    if (!two_axes) {
      combine_row(c.data(), m, w, penalty, sum.data(), row);
      continue;
    }
    int16_t* vertical = &c[size_t(horizontal) * w];
    uint8_t* hd = &h[size_t(d) * w];
    uint8_t* vd = &v[size_t(d) * w];
    combine_row(c.data(), horizontal, w, penalty, sum.data(), hd);
    combine_row(vertical, m - horizontal, w, penalty, sum.data(), vd);
    mark_outside(c.data(), w, hd);
    mark_outside(vertical, w, vd);
  }
  if (two_axes) combine_axes(h.data(), v.data(), dn, w, rows.data());
  transpose_into(rows.data(), dn, w, out);
}

// The problem turned so that a view lies right of the reference (the left-right check's view):
// transposed where no view is horizontal, then mirrored where none lies to the right; the grey
// views in that frame, and the share of the nearest view to the right.
struct TurnedViews {
  Orientation whole;
  std::vector<MatchedView> views;
  double lr_share = 0;
};

cv::Mat grey_of(const cv::Mat& m) { return tri_sgm_images(m, cv::Mat(), cv::Mat()).left; }

TurnedViews turned_views(const std::vector<MatchedView>& views) {
  TurnedViews t;
  t.whole.transposed = std::none_of(views.begin(), views.end(), [](const MatchedView& v) {
    return v.axis == ViewAxis::kHorizontal;
  });
  for (const MatchedView& v : views) {
    t.views.push_back({oriented(grey_of(v.image), t.whole),
                       t.whole.transposed ? ViewAxis::kHorizontal : v.axis, v.share});
  }
  t.whole.mirrored = std::none_of(t.views.begin(), t.views.end(), [](const MatchedView& v) {
    return v.axis == ViewAxis::kHorizontal && v.share > 0;
  });
  for (MatchedView& v : t.views) {
    if (t.whole.mirrored) {
      cv::Mat mirrored;  // not in place: the grey image may be the caller's own
      cv::flip(v.image, mirrored, 1);
      v.image = mirrored;
      if (v.axis == ViewAxis::kHorizontal) v.share = -v.share;
    }
    if (v.axis == ViewAxis::kHorizontal && v.share > 0) {
      t.lr_share = t.lr_share == 0 ? v.share : std::min(t.lr_share, v.share);
    }
  }
  return t;
}

}  // namespace

Volume<uint8_t> multi_view_cost(const cv::Mat& reference, const std::vector<MatchedView>& views,
                                const TriSgmOptions& o) {
  TriSgmOptions checked = o;
  checked.ratio = 1;  // not used here
  checked.validate();
  check_matched_views(views, reference.size());
  CV_Assert(reference.type() == CV_8UC1);
  const int h = reference.rows, w = reference.cols, m = static_cast<int>(views.size());
  // The horizontal views first, then the vertical ones: each axis's rows side by side.
  std::vector<int> order(m);
  for (int v = 0; v < m; ++v) order[v] = v;
  std::stable_partition(order.begin(), order.end(),
                        [&](int v) { return views[v].axis == ViewAxis::kHorizontal; });
  const int horizontal = static_cast<int>(std::count_if(
      views.begin(), views.end(), [](const auto& v) { return v.axis == ViewAxis::kHorizontal; }));
  const std::vector<ViewCosts> vc = all_view_costs(reference, views, order, cost_terms(o, m), o);
  Volume<uint8_t> cost(h, w, o.maxdisp, /*zeroed=*/false);  // every cell is written below
  parallel_for(h, o.threads, [&](int64_t y) {
    combine_views(vc, horizontal, static_cast<int>(y), w, o.maxdisp, o.occlusion_penalty,
                  cost.at(static_cast<int>(y), 0));
  });
  return cost;
}

TriSgmResult multi_view_sgm(const cv::Mat& reference, const std::vector<MatchedView>& views,
                            const TriSgmOptions& options) {
  check_image_side(reference.cols, reference.rows, "multi-view tri-sgm");
  check_matched_views(views, reference.size());
  const TurnedViews t = turned_views(views);
  const cv::Mat ref = oriented(grey_of(reference), t.whole);
  TriSgmOptions o = options;
  o.fill = false;  // in the reference's own frame, below
  TriSgmResult r = tri_sgm_select(tri_sgm_aggregate(multi_view_cost(ref, t.views, o), ref, o), ref,
                                  o, t.lr_share);
  // Back into the reference's frame: mirrored back, then transposed back.
  for (cv::Mat* map : {&r.disparity, &r.confidence}) {
    if (t.whole.mirrored) cv::flip(*map, *map, 1);
    if (t.whole.transposed) *map = map->t();
  }
  if (options.fill) fill_holes_with_background(r.disparity);
  return r;
}

}  // namespace tristereo
