#include "classical/tri_sgm.h"

// tri-sgm's aggregation along 8 paths (Hirschmueller's SGM): the reference (each path walked on
// its own, plain loops) and the fast kernel (4 paths a sweep, two sweeps in parallel), one
// dispatch point between them (TriSgmKernel).

#include <algorithm>
#include <thread>

#include "core/error.h"
#include "core/parallel.h"

namespace tristereo {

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

}  // namespace tristereo
