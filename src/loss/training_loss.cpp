#include "loss/training_loss.h"

#include "core/error.h"
#include "loss/losses.h"

namespace tristereo {

PhotometricViews parse_photometric_views(const std::string& name) {
  if (name == "right") return PhotometricViews::kRight;
  if (name == "middle") return PhotometricViews::kMiddle;
  if (name == "both") return PhotometricViews::kBoth;
  throw Error("photometric views '" + name + "': expected right, middle or both");
}

LossTerms training_loss(const std::vector<torch::Tensor>& outputs, const torch::Tensor& left,
                        const torch::Tensor& middle, const torch::Tensor& right,
                        const torch::Tensor& disparity, const torch::Tensor& valid,
                        const LossConfig& c, RigLayout layout) {
  if (outputs.size() > c.output_weights.size()) {
    throw Error("training loss: " + std::to_string(outputs.size()) + " outputs but " +
                std::to_string(c.output_weights.size()) + " output weights");
  }
  if (c.lambda_d > 0 && !disparity.defined()) {
    throw Error("training loss: lambda_d > 0 needs ground truth (a supervised dataset)");
  }
  // With fewer outputs than weights (eval-mode forward), the last weights apply.
  const size_t offset = c.output_weights.size() - outputs.size();
  LossTerms terms;
  torch::Tensor supervised_mask;
  if (c.lambda_d > 0) {
    supervised_mask = valid & (disparity > 0) & (disparity < c.maxdisp);
    terms.supervised_pixels = supervised_mask.sum().item<int64_t>();
  }
  for (size_t i = 0; i < outputs.size(); ++i) {
    const torch::Tensor& d = outputs[i];
    torch::Tensor total = torch::zeros({}, d.options());
    double ld = 0, lp = 0, ls = 0;
    if (c.lambda_d > 0) {
      const torch::Tensor l = huber_loss(d, disparity, supervised_mask, c.huber_delta);
      total = total + c.lambda_d * l;
      ld = l.item<double>();
    }
    if (c.lambda_p > 0) {
      torch::Tensor sum = torch::zeros({}, d.options());
      int views = 0;
      auto add = [&](const torch::Tensor& view, double scale, bool vertical) {
        torch::Tensor inside;
        const torch::Tensor recon = vertical ? warp_by_vertical_disparity(view, d, scale, &inside)
                                             : warp_by_disparity(view, d, scale, &inside);
        sum = sum + photometric_loss(left, recon, inside, c.alpha);
        ++views;
      };
      if (c.views != PhotometricViews::kMiddle) add(right, 1.0, false);
      // An L-shaped rig's Top (in `middle`) lies above Left: its match is d / r further down.
      const bool top = layout == RigLayout::kLShaped;
      if (c.views != PhotometricViews::kRight) add(middle, (top ? -1.0 : 1.0) / c.ratio, top);
      const torch::Tensor l = sum / views;
      total = total + c.lambda_p * l;
      lp = l.item<double>();
    }
    if (c.lambda_s > 0) {
      const torch::Tensor l = smoothness_loss(d, left);
      total = total + c.lambda_s * l;
      ls = l.item<double>();
    }
    const double w = c.output_weights[offset + i];
    terms.total = terms.total.defined() ? terms.total + w * total : w * total;
    terms.disparity = ld;
    terms.photometric = lp;
    terms.smoothness = ls;
  }
  return terms;
}

}  // namespace tristereo
