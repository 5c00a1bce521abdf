#include "model/cost_volume.h"

#include "core/error.h"
#include "model/mac_counter.h"
#include "model/stage_scope.h"

namespace tristereo {

torch::Tensor groupwise_correlation_volume(const torch::Tensor& ref, const torch::Tensor& target,
                                           int64_t levels, int64_t groups, KernelPath path) {
  if (ref.dim() != 4 || ref.sizes() != target.sizes()) {
    throw Error("groupwise_correlation_volume: expected two B x C x H x W features of one shape");
  }
  const int64_t batch = ref.size(0), channels = ref.size(1), height = ref.size(2),
                width = ref.size(3);
  if (channels % groups != 0) {
    throw Error("groupwise_correlation_volume: " + std::to_string(channels) +
                " channels do not split into " + std::to_string(groups) + " groups");
  }
  StageScope scope("cost_volume");
  // Row-contiguous features (the fast path's are channels-last): the slices below then read
  // contiguous runs and the group mean reduces over an outer axis, which vectorises. Each level
  // is written into the volume in place (no list of slices stacked afterwards: half the memory).
  const torch::Tensor r = ref.contiguous(), t = target.contiguous();
  const auto layout =
      path == KernelPath::kFast ? at::MemoryFormat::ChannelsLast3d : at::MemoryFormat::Contiguous;
  // empty + zero_: torch::zeros drops the options' memory format (the volume came out
  // contiguous and each consumer converted it, one volume copy).
  torch::Tensor volume =
      torch::empty({batch, groups, levels, height, width}, r.options().memory_format(layout))
          .zero_();
  int64_t products = 0;
  for (int64_t d = 0; d < std::min(levels, width); ++d) {
    const torch::Tensor product = r.narrow(3, d, width - d) * t.narrow(3, 0, width - d);
    volume.select(2, d)
        .narrow(3, d, width - d)
        .copy_(product.view({batch, groups, channels / groups, height, width - d}).mean(2));
    products += batch * channels * height * (width - d);
  }
  MacCounter::record_other(products);
  return volume;
}

}  // namespace tristereo
