#include "metrics/disparity_metrics.h"

namespace tristereo {

void MetricSums::add(const MetricSums& o) {
  pixels += o.pixels;
  abs_error += o.abs_error;
  rel_error += o.rel_error;
  d1_outliers += o.d1_outliers;
  px1_outliers += o.px1_outliers;
  rel1_outliers += o.rel1_outliers;
  bad2_outliers += o.bad2_outliers;
  gross_outliers += o.gross_outliers;
}

void MetricBreakdown::add(const MetricBreakdown& o) {
  all.add(o.all);
  for (int r = 0; r < 3; ++r) ranges[r].add(o.ranges[r]);
}

DisparityMetrics finalize(const MetricSums& s) {
  DisparityMetrics m;
  m.pixels = s.pixels;
  if (s.pixels == 0) return m;
  const double n = static_cast<double>(s.pixels);
  m.epe = s.abs_error / n;
  m.d1 = 100.0 * s.d1_outliers / n;
  m.px1 = 100.0 * s.px1_outliers / n;
  m.mre = s.rel_error / n;
  m.pxre1 = 100.0 * s.rel1_outliers / n;
  m.bad2 = 100.0 * s.bad2_outliers / n;
  m.gross = 100.0 * s.gross_outliers / n;
  return m;
}

namespace {

MetricSums sums_over(const torch::Tensor& e, const torch::Tensor& gt, const torch::Tensor& mask) {
  MetricSums s;
  const torch::Tensor ev = e.masked_select(mask), gv = gt.masked_select(mask);
  s.pixels = ev.numel();
  if (s.pixels == 0) return s;
  const torch::Tensor rel = ev / gv;
  s.abs_error = ev.sum().item<double>();
  s.rel_error = rel.sum().item<double>();
  s.d1_outliers = ((ev > 3.0) & (ev > 0.05 * gv)).sum().item<int64_t>();
  s.px1_outliers = (ev >= 1.0).sum().item<int64_t>();
  s.rel1_outliers = (rel >= kRelativeErrorThreshold).sum().item<int64_t>();
  s.bad2_outliers = (ev > 2.0).sum().item<int64_t>();
  s.gross_outliers = (ev > kGrossError).sum().item<int64_t>();
  return s;
}

}  // namespace

MetricBreakdown measure_disparity(const torch::Tensor& pred, const torch::Tensor& gt,
                                  const torch::Tensor& valid, double maxdisp) {
  torch::NoGradGuard no_grad;
  const torch::Tensor p = pred.detach().to(torch::kFloat64), g = gt.to(torch::kFloat64);
  const torch::Tensor mask = valid.to(torch::kBool) & (g > 0) & (g < maxdisp);
  const torch::Tensor e = (p - g).abs();
  MetricBreakdown b;
  b.all = sums_over(e, g, mask);
  const double third = maxdisp / 3.0;
  b.ranges[kFar] = sums_over(e, g, mask & (g < third));
  b.ranges[kMiddle] = sums_over(e, g, mask & (g >= third) & (g < 2 * third));
  b.ranges[kNear] = sums_over(e, g, mask & (g >= 2 * third));
  return b;
}

}  // namespace tristereo
