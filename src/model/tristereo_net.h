#pragma once

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/rig.h"
#include "core/variant.h"
#include "model/batch_norm_statistics.h"
#include "model/disparity_head.h"
#include "model/feature_extraction.h"
#include "model/fusion.h"
#include "model/guided_volume.h"
#include "model/hourglass.h"
#include "model/layers.h"
#include "model/model_config.h"

namespace tristereo {

// TriStereoNet (docs/design.md §2) and its variants. Inputs are ImageNet-normalised B x 3 x H x W
// images with H, W multiples of 16 (`predict` does normalisation and padding); every output is a
// B x H x W disparity on the wide (LR) scale.
class TriStereoNetImpl : public torch::nn::Module, public DualKernel {
 public:
  explicit TriStereoNetImpl(const ModelConfig& config = {});

  // Training mode: {deep-supervision output (classif0), final output (classif1)};
  // eval mode: {final output}. Binocular variants ignore the view they do not use. `hints`
  // (optional, B x H x W wide-scale px, 0 = none) guide both cost volumes (guide_volume); the
  // paper's network is the one without. `ratio`: the views' baseline ratio b_LR / b_LM in
  // [1, ModelConfig::kMaxRatio] (1: a stereo pair, M := R); 0: the config's. Geometry is an
  // argument, not state: one network serves triples and pairs at once. `layout` kLShaped: `middle`
  // is an L-shaped rig's Top view (above Left, at b_LR / ratio), its cost volume built along the
  // columns (vertical_correlation_volume, the paper's 90-degree turn) and aligned and fused as the
  // Middle's; the same weights.
  std::vector<torch::Tensor> forward(const torch::Tensor& left, const torch::Tensor& middle,
                                     const torch::Tensor& right, const torch::Tensor& hints = {},
                                     double ratio = 0, RigLayout layout = RigLayout::kInline);

  // Inference on [0, 1] RGB images of any size: normalises, pads top and right to multiples of
  // 16, runs the final head without autograd and crops back. Returns B x H x W: the soft-argmin
  // as trained, or with `estimate_radius` > 0 disparity_near_mode's estimate. `hints` as forward's
  // (B x H x W at the images' size; padded here), `ratio` as forward's.
  torch::Tensor predict(const torch::Tensor& left, const torch::Tensor& middle,
                        const torch::Tensor& right, double estimate_radius = 0,
                        const torch::Tensor& hints = {}, double ratio = 0,
                        RigLayout layout = RigLayout::kInline);

  // The binocular deployment: a stereo pair, the right image fed in place of the middle one,
  // at ratio 1.
  torch::Tensor predict_pair(const torch::Tensor& left, const torch::Tensor& right) {
    return predict(left, right, right, 0, {}, 1.0);
  }

  // predict, and how sure the network is of each pixel: the probability mass of its disparity
  // distribution within `radius` px of the estimate (disparity_confidence), B x H x W in [0, 1].
  // With `estimate_radius` > 0 the estimate is disparity_near_mode's (the distribution's mean
  // within that many px of its most probable level) instead of the trained soft-argmin.
  struct Prediction {
    torch::Tensor disparity, confidence;
  };
  Prediction predict_with_confidence(const torch::Tensor& left, const torch::Tensor& middle,
                                     const torch::Tensor& right, double radius,
                                     double estimate_radius = 0, const torch::Tensor& hints = {},
                                     double ratio = 0, RigLayout layout = RigLayout::kInline);

  // config().ratio: the rig's baseline ratio r = b_LR / b_LM the weights were trained for, which
  // calls without one run at (and checkpoints record). Only the spline alignment depends on it,
  // so the same weights serve any rig: a call's own geometry is forward's `ratio`.
  const ModelConfig& config() const { return config_; }
  // The disparity range (a multiple of 16): only the cost-volume depth, the spline alignment and
  // the regression depend on it, so weights trained at one maxdisp run at another.
  void set_maxdisp(int64_t maxdisp);
  // Where predict's batch norms take their statistics (default: the running ones).
  void set_batch_norm_statistics(BatchNormStatistics s) { batch_norm_statistics_ = s; }
  BatchNormStatistics batch_norm_statistics() const { return batch_norm_statistics_; }
  // The formulation every layer runs (default fast; the reference is the tests' oracle).
  void set_kernel_path(KernelPath path) { tristereo::set_kernel_path(*this, path); }
  const Variant& variant() const { return variant_; }
  // Number of cost-volume levels, maxdisp / 4.
  int64_t levels() const { return config_.maxdisp / 4; }

 private:
  void reconfigure(const ModelConfig& config);  // validates; drops the alignment matrices
  // The D x D spline matrix of `ratio` (0: the config's), built once per ratio and kept.
  torch::Tensor alignment(double ratio) const;
  torch::Tensor pre_hourglass(torch::Tensor volume);
  torch::Tensor narrow_volume(const torch::Tensor& left_feat, const torch::Tensor& middle_feat,
                              double ratio, RigLayout layout);
  // The classifiers' costs (B x 1 x maxdisp/4 x H/4 x W/4): {classif1} in eval mode,
  // {classif0, classif1} in training; forward regresses them.
  std::vector<torch::Tensor> head_costs(const torch::Tensor& left, const torch::Tensor& middle,
                                        const torch::Tensor& right, const torch::Tensor& hints,
                                        double ratio, RigLayout layout);
  // predict's padding and checks around head_costs, in eval mode without autograd; `radius`
  // > 0 adds the confidence, `estimate_radius` > 0 estimates near the mode.
  Prediction run_padded(const torch::Tensor& left, const torch::Tensor& middle,
                        const torch::Tensor& right, double radius, double estimate_radius,
                        const torch::Tensor& hints, double ratio, RigLayout layout);

  ModelConfig config_;
  BatchNormStatistics batch_norm_statistics_ = BatchNormStatistics::kRunning;
  Variant variant_;
  // Spline matrices by ratio; not parameters or buffers (not saved). Calls on other threads may
  // add one at once.
  mutable std::map<double, torch::Tensor> alignments_;
  mutable std::mutex alignments_mutex_;

  FeatureExtraction feature_extraction_{nullptr};
  ReLUChain3d dres0_{nullptr}, dres1_{nullptr};
  VolumeFusion fusion_{nullptr};
  Hourglass dres2_{nullptr};
  Classifier classif0_{nullptr}, classif1_{nullptr};
};
TORCH_MODULE(TriStereoNet);

// ImageNet normalisation of [0, 1] RGB images (B x 3 x H x W).
torch::Tensor normalize_imagenet(const torch::Tensor& images);

// Number of trainable parameters of the inference graph (all but the training head classif0),
// per top-level module in registration order.
std::vector<std::pair<std::string, int64_t>> inference_parameter_counts(TriStereoNetImpl& net);

}  // namespace tristereo
