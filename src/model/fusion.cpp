#include "model/fusion.h"

#include "core/error.h"
#include "model/mac_counter.h"
#include "model/stage_scope.h"

namespace tristereo {

VolumeFusionImpl::VolumeFusionImpl(FusionMethod method, int64_t channels)
    : method_(method), channels_(channels) {
  if (method == FusionMethod::kGuidedAddition) {
    const ConvOptions depthwise{channels, channels, 3, 1, 1, 1, /*groups=*/channels};
    narrow_ = register_module("narrow", ConvBn3d(depthwise));
    wide_ = register_module("wide", ConvBn3d(depthwise));
  }
}

int64_t VolumeFusionImpl::out_channels() const {
  return method_ == FusionMethod::kCat ? 2 * channels_ : channels_;
}

torch::Tensor VolumeFusionImpl::forward(const torch::Tensor& narrow, const torch::Tensor& wide) {
  switch (method_) {
    case FusionMethod::kAdd:
      return narrow + wide;
    case FusionMethod::kAvg:
      return 0.5 * (narrow + wide);
    case FusionMethod::kMax:
      return torch::maximum(narrow, wide);
    case FusionMethod::kTop:
      return std::get<0>(torch::cat({narrow, wide}, 1).topk(channels_, 1));
    case FusionMethod::kCat:
      return torch::cat({narrow, wide}, 1);
    case FusionMethod::kGuidedAddition: {
      torch::Tensor n, w;
      {
        StageScope scope("ga.narrow");
        n = narrow_->forward(narrow);
      }
      {
        StageScope scope("ga.wide");
        w = wide_->forward(wide);
      }
      return sum_of_fresh(n, w);
    }
    case FusionMethod::kNone:
      break;
  }
  throw Error("VolumeFusion: no fusion method for a binocular variant");
}

}  // namespace tristereo
