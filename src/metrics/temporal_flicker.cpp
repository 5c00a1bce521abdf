#include "metrics/temporal_flicker.h"

#include <limits>

#include "core/error.h"

namespace tristereo {

void FlickerSums::add(const FlickerSums& o) {
  pixels += o.pixels;
  abs_change += o.abs_change;
  over_1px += o.over_1px;
}

Flicker finalize(const FlickerSums& s) {
  Flicker f;
  f.pixels = s.pixels;
  if (s.pixels == 0) return f;
  f.mean = s.abs_change / static_cast<double>(s.pixels);
  f.over_1px = 100.0 * static_cast<double>(s.over_1px) / static_cast<double>(s.pixels);
  return f;
}

torch::Tensor scored_error(const torch::Tensor& pred, const torch::Tensor& gt,
                           const torch::Tensor& valid, double maxdisp) {
  torch::NoGradGuard no_grad;
  const torch::Tensor g = gt.to(torch::kFloat64);
  const torch::Tensor scored = valid.to(torch::kBool) & (g > 0) & (g < maxdisp);
  return torch::where(scored, pred.detach().to(torch::kFloat64) - g,
                      torch::full_like(g, std::numeric_limits<double>::quiet_NaN()));
}

FlickerSums measure_flicker(const torch::Tensor& previous_error, const torch::Tensor& error) {
  if (previous_error.sizes() != error.sizes()) {
    throw Error("flicker: consecutive frames differ in size");
  }
  const torch::Tensor change = (error - previous_error).abs();
  const torch::Tensor both = ~torch::isnan(change);
  const torch::Tensor c = change.masked_select(both);
  FlickerSums s;
  s.pixels = c.numel();
  if (s.pixels == 0) return s;
  s.abs_change = c.sum().item<double>();
  s.over_1px = (c > 1.0).sum().item<int64_t>();
  return s;
}

}  // namespace tristereo
