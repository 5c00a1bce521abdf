#pragma once

// The paper's disparity metrics (docs/design.md §3) over valid pixels (0 < d_gt < maxdisp),
// overall and per depth range: far / middle / near thirds of [0, maxdisp) in ground-truth
// disparity.

#include <array>
#include <cstdint>
#include <string>

#include <torch/torch.h>

namespace tristereo {

// px-re-1 counts pixels whose relative error |e| / d_gt is at least 1 (the error as large as the
// disparity itself): the paper's tables give px-re-1 well below D1, which only this reading fits.
inline constexpr double kRelativeErrorThreshold = 1.0;
// An error beyond this many px is no sub-pixel or edge error but another surface: the far-away
// blobs a network can paint on a blank wall.
inline constexpr double kGrossError = 20.0;

// Sums over pixels, so that images and batches add up exactly.
struct MetricSums {
  int64_t pixels = 0;
  double abs_error = 0;        // sum |e|
  double rel_error = 0;        // sum |e| / d_gt
  int64_t d1_outliers = 0;     // |e| > 3 px and |e| > 5 % of d_gt (KITTI)
  int64_t px1_outliers = 0;    // |e| >= 1 px
  int64_t rel1_outliers = 0;   // |e| / d_gt >= kRelativeErrorThreshold
  int64_t bad2_outliers = 0;   // |e| > 2 px (Middlebury's bad-2)
  int64_t gross_outliers = 0;  // |e| > kGrossError px: a blob of the wrong surface

  void add(const MetricSums& o);
};

struct DisparityMetrics {
  int64_t pixels = 0;
  double epe = 0;    // mean |e|, px
  double d1 = 0;     // %
  double px1 = 0;    // %
  double mre = 0;    // mean relative error |e| / d_gt, a fraction (as the paper's tables)
  double pxre1 = 0;  // %, relative error >= 1 (|e| >= d_gt)
  double bad2 = 0;   // %, |e| > 2 px
  double gross = 0;  // %, |e| > kGrossError px
};

DisparityMetrics finalize(const MetricSums& s);

enum DepthRange { kFar = 0, kMiddle = 1, kNear = 2 };
inline const char* range_name(int r) {
  return r == kFar ? "far" : r == kMiddle ? "middle" : "near";
}

struct MetricBreakdown {
  MetricSums all;
  std::array<MetricSums, 3> ranges;  // indexed by DepthRange

  void add(const MetricBreakdown& o);
};

// pred, gt: H x W or B x H x W; valid: where ground truth exists (combined with 0 < gt < maxdisp).
MetricBreakdown measure_disparity(const torch::Tensor& pred, const torch::Tensor& gt,
                                  const torch::Tensor& valid, double maxdisp);

}  // namespace tristereo
