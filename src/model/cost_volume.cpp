#include "model/cost_volume.h"

#include "core/error.h"
#include "model/mac_counter.h"

namespace tristereo {

torch::Tensor groupwise_correlation_volume(const torch::Tensor& ref, const torch::Tensor& target,
                                           int64_t levels, int64_t groups) {
  if (ref.dim() != 4 || ref.sizes() != target.sizes()) {
    throw Error("groupwise_correlation_volume: expected two B x C x H x W features of one shape");
  }
  const int64_t batch = ref.size(0), channels = ref.size(1), height = ref.size(2),
                width = ref.size(3);
  if (channels % groups != 0) {
    throw Error("groupwise_correlation_volume: " + std::to_string(channels) +
                " channels do not split into " + std::to_string(groups) + " groups");
  }
  MacScope scope("cost_volume");
  // Row-contiguous features (the fast path's are channels-last): the slices below then read
  // contiguous runs and the group mean reduces over an outer axis, which vectorises.
  const torch::Tensor r = ref.contiguous(), t = target.contiguous();
  std::vector<torch::Tensor> slices;
  slices.reserve(levels);
  int64_t products = 0;
  for (int64_t d = 0; d < levels; ++d) {
    if (d >= width) {
      slices.push_back(torch::zeros({batch, groups, height, width}, ref.options()));
      continue;
    }
    torch::Tensor product = r.narrow(3, d, width - d) * t.narrow(3, 0, width - d);
    torch::Tensor corr =
        product.view({batch, groups, channels / groups, height, width - d}).mean(2);
    slices.push_back(torch::constant_pad_nd(corr, {d, 0}));
    products += batch * channels * height * (width - d);
  }
  MacCounter::record_other(products);
  return torch::stack(slices, 2);
}

}  // namespace tristereo
