#include "model/tristereo_net.h"

#include <fmt/format.h>

#include <optional>
#include <utility>

#include "core/error.h"
#include "model/cost_volume.h"
#include "model/mac_counter.h"
#include "model/spline_alignment.h"
#include "model/stage_scope.h"

namespace tristereo {

namespace {
constexpr int64_t kVolumeChannels = 32;  // channels after dres0
}

void ModelConfig::validate() const {
  parse_variant(variant);
  if (maxdisp <= 0 || maxdisp % 16 != 0 || maxdisp > kMaxMaxdisp) {
    throw Error(
        "maxdisp must be a positive multiple of 16 (the hourglass halves maxdisp/4 "
        "twice) of at most " +
        std::to_string(kMaxMaxdisp) + ", got " + std::to_string(maxdisp));
  }
  if (groups <= 0 || FeatureExtractionImpl::kChannels % groups != 0) {
    throw Error("groups must divide the 320 feature channels, got " + std::to_string(groups));
  }
  check_ratio(ratio);
}

void ModelConfig::check_ratio(double ratio) {
  if (!(ratio >= 1 && ratio <= kMaxRatio)) {
    throw Error(
        fmt::format("ratio (b_LR / b_LM) must be between 1 and {:g}, got {:g}", kMaxRatio, ratio));
  }
}

TriStereoNetImpl::TriStereoNetImpl(const ModelConfig& config)
    : config_(config), variant_(parse_variant(config.variant)) {
  config_.validate();

  feature_extraction_ = register_module("feature_extraction", FeatureExtraction());
  const bool cost_fusion = variant_.level == FusionLevel::kCost;
  if (cost_fusion) fusion_ = VolumeFusion(variant_.method, config_.groups);
  const int64_t dres0_in = cost_fusion ? fusion_->out_channels() : config_.groups;
  dres0_ = register_module(
      "dres0", ReLUChain3d(std::vector<ConvOptions>{{dres0_in, kVolumeChannels, 3, 1, 1},
                                                    {kVolumeChannels, kVolumeChannels, 3, 1, 1}},
                           true));
  dres1_ = register_module(
      "dres1", ReLUChain3d(std::vector<ConvOptions>{{kVolumeChannels, kVolumeChannels, 3, 1, 1},
                                                    {kVolumeChannels, kVolumeChannels, 3, 1, 1}},
                           false));
  if (variant_.level == FusionLevel::kPreHourglass || variant_.level == FusionLevel::kHourglass) {
    fusion_ = VolumeFusion(variant_.method, kVolumeChannels);
  }
  // The fusion's parameters (guided addition only) go under "ga", GwcNet-style naming.
  if (fusion_)
    register_module(variant_.method == FusionMethod::kGuidedAddition ? "ga" : "fusion", fusion_);
  dres2_ = register_module("dres2", Hourglass(kVolumeChannels));
  classif0_ = register_module("classif0", Classifier(kVolumeChannels));
  classif1_ = register_module("classif1", Classifier(kVolumeChannels));
  init_gwcnet_weights(*this);
}

void TriStereoNetImpl::reconfigure(const ModelConfig& c) {
  c.validate();
  config_ = c;
  const std::lock_guard<std::mutex> lock(alignments_mutex_);
  alignments_.clear();  // their depth is the levels'
}

torch::Tensor TriStereoNetImpl::alignment(double ratio) const {
  if (ratio == 0) ratio = config_.ratio;
  ModelConfig::check_ratio(ratio);
  const std::lock_guard<std::mutex> lock(alignments_mutex_);
  torch::Tensor& m = alignments_[ratio];
  if (!m.defined()) m = natural_spline_matrix(levels(), ratio);
  return m;
}

void TriStereoNetImpl::set_maxdisp(int64_t maxdisp) {
  if (maxdisp == config_.maxdisp) return;
  ModelConfig c = config_;
  c.maxdisp = maxdisp;
  reconfigure(c);
}

torch::Tensor TriStereoNetImpl::pre_hourglass(torch::Tensor volume) {
  torch::Tensor cost;
  {
    StageScope scope("dres0");
    cost = dres0_->forward(std::move(volume));  // the chain lets go of it after its first layer
  }
  StageScope scope("dres1");
  return sum_of_fresh(dres1_->forward(cost), cost);
}

torch::Tensor TriStereoNetImpl::narrow_volume(const torch::Tensor& left_feat,
                                              const torch::Tensor& middle_feat, double ratio,
                                              RigLayout layout) {
  // Level d of the wide volume sees the narrow pair at d / r; an L-shaped rig's along columns.
  const torch::Tensor volume = layout == RigLayout::kLShaped
                                   ? vertical_correlation_volume(left_feat, middle_feat, levels(),
                                                                 config_.groups, kernel_path())
                                   : groupwise_correlation_volume(left_feat, middle_feat, levels(),
                                                                  config_.groups, kernel_path());
  return align_disparity_axis(volume, alignment(ratio), kernel_path());
}

std::vector<torch::Tensor> TriStereoNetImpl::forward(const torch::Tensor& left,
                                                     const torch::Tensor& middle,
                                                     const torch::Tensor& right,
                                                     const torch::Tensor& hints, double ratio,
                                                     RigLayout layout) {
  const int64_t height = left.size(2), width = left.size(3);
  std::vector<torch::Tensor> disparities;
  for (const torch::Tensor& cost : head_costs(left, middle, right, hints, ratio, layout)) {
    disparities.push_back(regress_disparity(cost, config_.maxdisp, height, width, kernel_path()));
  }
  return disparities;
}

std::vector<torch::Tensor> TriStereoNetImpl::head_costs(const torch::Tensor& left,
                                                        const torch::Tensor& middle,
                                                        const torch::Tensor& right,
                                                        const torch::Tensor& hints, double ratio,
                                                        RigLayout layout) {
  const int64_t height = left.size(2), width = left.size(3);
  if (height % 16 != 0 || width % 16 != 0) {
    throw Error("TriStereoNet::forward: image size " + std::to_string(height) + "x" +
                std::to_string(width) + " is not a multiple of 16 (use predict, which pads)");
  }
  const bool use_middle = variant_.pair != StreamPair::kLeftRight;
  const bool use_right = variant_.pair != StreamPair::kLeftMiddle;
  torch::Tensor f_left, f_middle, f_right;
  {
    StageScope scope("feature_extraction");
    f_left = feature_extraction_->forward(left);
    if (use_middle) f_middle = feature_extraction_->forward(middle);
    if (use_right) f_right = feature_extraction_->forward(right);
  }
  torch::Tensor narrow =
      use_middle ? narrow_volume(f_left, f_middle, ratio, layout) : torch::Tensor();
  torch::Tensor wide = use_right ? groupwise_correlation_volume(f_left, f_right, levels(),
                                                                config_.groups, kernel_path())
                                 : torch::Tensor();
  if (hints.defined()) {
    // Both volumes are on the wide scale's levels (the narrow one after its alignment).
    StageScope scope("guide");
    if (hints.size(0) != left.size(0) || hints.size(1) != height || hints.size(2) != width) {
      throw Error("TriStereoNet: hints of " + c10::str(hints.sizes()) + " for images of " +
                  c10::str(left.sizes()));
    }
    const VolumeHints h = volume_hints(hints, 4);
    if (narrow.defined()) narrow = guide_volume(narrow, h, GuideOptions{});
    if (wide.defined()) wide = guide_volume(wide, h, GuideOptions{});
  }

  torch::Tensor before_hourglass, after_hourglass;
  switch (variant_.level) {
    case FusionLevel::kNone:
      before_hourglass = pre_hourglass(std::exchange(use_middle ? narrow : wide, {}));
      break;
    case FusionLevel::kCost:
      before_hourglass =
          pre_hourglass(fusion_->forward(std::exchange(narrow, {}), std::exchange(wide, {})));
      break;
    case FusionLevel::kPreHourglass: {
      // Each cost volume is let go once its stream has used it (inference memory).
      torch::Tensor n = pre_hourglass(std::exchange(narrow, {}));
      torch::Tensor w = pre_hourglass(std::exchange(wide, {}));
      before_hourglass = fusion_->forward(n, w);
      break;
    }
    case FusionLevel::kHourglass: {
      torch::Tensor n = pre_hourglass(std::exchange(narrow, {}));
      torch::Tensor w = pre_hourglass(std::exchange(wide, {}));
      {
        StageScope scope("dres2");
        after_hourglass = fusion_->forward(dres2_->forward(n), dres2_->forward(w));
      }
      // The deep-supervision head sees the parameter-free mean of the two streams.
      if (is_training()) before_hourglass = 0.5 * (n + w);
      break;
    }
  }
  if (!after_hourglass.defined()) {
    StageScope scope("dres2");
    after_hourglass = dres2_->forward(before_hourglass);
  }
  auto head = [](ClassifierImpl& classifier, const torch::Tensor& volume, const char* scope) {
    StageScope s(scope);
    return classifier.forward(volume);
  };
  torch::Tensor final_cost = head(*classif1_, after_hourglass, "classif1");
  if (!is_training()) return {final_cost};
  return {head(*classif0_, before_hourglass, "classif0"), final_cost};
}

torch::Tensor normalize_imagenet(const torch::Tensor& images) {
  const auto opts = images.options();
  torch::Tensor mean = torch::tensor({0.485, 0.456, 0.406}, opts).view({1, 3, 1, 1});
  torch::Tensor std = torch::tensor({0.229, 0.224, 0.225}, opts).view({1, 3, 1, 1});
  return (images - mean) / std;
}

torch::Tensor TriStereoNetImpl::predict(const torch::Tensor& left, const torch::Tensor& middle,
                                        const torch::Tensor& right, double estimate_radius,
                                        const torch::Tensor& hints, double ratio,
                                        RigLayout layout) {
  return run_padded(left, middle, right, 0.0, estimate_radius, hints, ratio, layout).disparity;
}

TriStereoNetImpl::Prediction TriStereoNetImpl::predict_with_confidence(
    const torch::Tensor& left, const torch::Tensor& middle, const torch::Tensor& right,
    double radius, double estimate_radius, const torch::Tensor& hints, double ratio,
    RigLayout layout) {
  if (!(radius > 0)) throw Error("TriStereoNet: the confidence radius must be positive");
  return run_padded(left, middle, right, radius, estimate_radius, hints, ratio, layout);
}

TriStereoNetImpl::Prediction TriStereoNetImpl::run_padded(const torch::Tensor& left,
                                                          const torch::Tensor& middle,
                                                          const torch::Tensor& right, double radius,
                                                          double estimate_radius,
                                                          const torch::Tensor& hints, double ratio,
                                                          RigLayout layout) {
  if (!(estimate_radius >= 0)) throw Error("TriStereoNet: the estimate radius must be >= 0");
  for (const torch::Tensor* view : {&middle, &right}) {
    if (view->sizes() != left.sizes()) {
      throw Error("TriStereoNet::predict: views differ in size (" + c10::str(left.sizes()) +
                  " vs " + c10::str(view->sizes()) + ")");
    }
  }
  if (left.dim() != 4 || left.size(1) != 3) {
    throw Error("TriStereoNet::predict: expected B x 3 x H x W images, got " +
                c10::str(left.sizes()));
  }
  torch::NoGradGuard no_grad;
  const int64_t height = left.size(2), width = left.size(3);
  const int64_t pad_top = (16 - height % 16) % 16, pad_right = (16 - width % 16) % 16;
  auto prepare = [&](const torch::Tensor& image) {
    return torch::constant_pad_nd(normalize_imagenet(image), {0, pad_right, pad_top, 0}, 0.0);
  };
  // Only a module in training is switched (and back): calls in eval mode write nothing to it.
  const bool was_training = is_training();
  if (was_training) eval();
  torch::Tensor cost;
  {
    std::optional<InputStatisticsScope> own_statistics;
    if (batch_norm_statistics_ == BatchNormStatistics::kInput) own_statistics.emplace();
    const torch::Tensor padded_hints =
        hints.defined() ? torch::constant_pad_nd(hints, {0, pad_right, pad_top, 0}, 0.0) : hints;
    cost = head_costs(prepare(left), prepare(middle), prepare(right), padded_hints, ratio, layout)
               .back();
  }
  if (was_training) train();
  auto crop = [&](const torch::Tensor& t) {
    return t.narrow(1, pad_top, height).narrow(2, 0, width);
  };
  const int64_t h = height + pad_top, w = width + pad_right;
  Prediction p;
  if (estimate_radius > 0 && radius > 0) {  // one pass over the distribution for both
    const auto [disparity, confidence] =
        disparity_near_mode_with_confidence(cost, config_.maxdisp, h, w, estimate_radius, radius);
    p.disparity = crop(disparity);
    p.confidence = crop(confidence);
    return p;
  }
  const torch::Tensor disparity =
      estimate_radius > 0 ? disparity_near_mode(cost, config_.maxdisp, h, w, estimate_radius)
                          : regress_disparity(cost, config_.maxdisp, h, w, kernel_path());
  p.disparity = crop(disparity);
  if (radius > 0) {
    p.confidence = crop(disparity_confidence(cost, disparity, config_.maxdisp, radius));
  }
  return p;
}

std::vector<std::pair<std::string, int64_t>> inference_parameter_counts(TriStereoNetImpl& net) {
  std::vector<std::pair<std::string, int64_t>> counts;
  for (const auto& child : net.named_children()) {
    if (child.key() == "classif0") continue;
    int64_t n = 0;
    for (const auto& p : child.value()->parameters()) n += p.numel();
    if (n > 0) counts.emplace_back(child.key(), n);
  }
  return counts;
}

}  // namespace tristereo
