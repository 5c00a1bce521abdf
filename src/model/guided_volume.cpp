#include "model/guided_volume.h"

#include <fmt/format.h>

#include "core/error.h"

namespace tristereo {

void GuideOptions::validate() const {
  if (!(peak >= 1 && peak <= 1000)) {
    throw Error(fmt::format("guide: the peak k must be in [1, 1000], got {}", peak));
  }
  if (!(width > 0 && width <= 64)) {
    throw Error(fmt::format("guide: the width c must be in (0, 64] levels, got {}", width));
  }
}

VolumeHints volume_hints(const torch::Tensor& hints, int64_t factor) {
  if (hints.dim() != 3 || hints.size(1) % factor != 0 || hints.size(2) % factor != 0) {
    throw Error("guide: hints must be B x H x W with H, W multiples of " + std::to_string(factor) +
                ", got " + c10::str(hints.sizes()));
  }
  torch::NoGradGuard no_grad;  // hints are inputs, never trained
  const torch::Tensor h = hints.to(torch::kFloat32).unsqueeze(1);
  // NaN and negative values are no hints (a sparse file's holes may be either).
  const torch::Tensor valid = (h > 0).to(torch::kFloat32);
  const torch::Tensor value = torch::where(h > 0, h, torch::zeros_like(h));
  const torch::Tensor count = torch::avg_pool2d(valid, factor);
  const torch::Tensor sum = torch::avg_pool2d(value, factor);
  VolumeHints out;
  out.valid = (count > 0).to(torch::kFloat32).squeeze(1);
  out.level = (sum / count.clamp_min(1e-12) / static_cast<double>(factor)).squeeze(1) * out.valid;
  return out;
}

torch::Tensor guide_weights(const VolumeHints& hints, int64_t levels, const GuideOptions& options) {
  options.validate();
  const auto opts = hints.level.options();
  const torch::Tensor d = torch::arange(levels, opts).view({1, levels, 1, 1});
  const torch::Tensor v = hints.valid.unsqueeze(1);
  const torch::Tensor offset = d - hints.level.unsqueeze(1);
  const torch::Tensor gauss =
      torch::exp(offset * offset * (-0.5 / (options.width * options.width)));
  return (1 - v + v * options.peak * gauss).unsqueeze(1);
}

torch::Tensor guide_volume(const torch::Tensor& volume, const VolumeHints& hints,
                           const GuideOptions& options) {
  if (!hints.defined()) return volume;
  if (volume.dim() != 5 || hints.level.size(0) != volume.size(0) ||
      hints.level.size(1) != volume.size(3) || hints.level.size(2) != volume.size(4)) {
    throw Error("guide: hints of " + c10::str(hints.level.sizes()) + " for a volume of " +
                c10::str(volume.sizes()));
  }
  const torch::Tensor w = guide_weights(hints, volume.size(2), options).to(volume.scalar_type());
  return (volume * w).contiguous(volume.suggest_memory_format());
}

}  // namespace tristereo
