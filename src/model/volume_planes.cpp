#include "model/volume_planes.h"

#include <algorithm>

#include "core/error.h"

namespace tristereo {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

// The output depths [lo, hi) whose tap `offset` reads a slice inside [0, depth).
std::pair<int64_t, int64_t> valid_range(int64_t offset, int64_t stride, int64_t depth,
                                        int64_t out_depth) {
  const int64_t lo = offset >= 0 ? 0 : (-offset + stride - 1) / stride;
  const int64_t last_in = depth - 1 - offset;  // the largest stride*d that stays inside
  const int64_t hi = last_in < 0 ? 0 : std::min(out_depth, last_in / stride + 1);
  return {lo, std::max(lo, hi)};
}

// The view of tap t inside the stacked N x D' x H x W x (T, C) or (C, T) buffer.
torch::Tensor tap_view(const torch::Tensor& stacked, int64_t t, TapOrder order) {
  return order == TapOrder::kTapMajor ? stacked.select(4, t) : stacked.select(5, t);
}

class DepthTaps : public torch::autograd::Function<DepthTaps> {
 public:
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& volume,
                               std::vector<int64_t> offsets, int64_t stride, int64_t out_depth,
                               TapOrder order) {
    const int64_t n = volume.size(0), c = volume.size(1), depth = volume.size(2),
                  h = volume.size(3), w = volume.size(4);
    const int64_t taps = static_cast<int64_t>(offsets.size());
    // N x D x H x W x C memory, viewed without a copy when the volume is channels-last-3d.
    const torch::Tensor v =
        volume.contiguous(at::MemoryFormat::ChannelsLast3d).permute({0, 2, 3, 4, 1});
    const std::vector<int64_t> shape = order == TapOrder::kTapMajor
                                           ? std::vector<int64_t>{n, out_depth, h, w, taps, c}
                                           : std::vector<int64_t>{n, out_depth, h, w, c, taps};
    torch::Tensor stacked = torch::empty(shape, volume.options());
    for (int64_t t = 0; t < taps; ++t) {
      torch::Tensor dst = tap_view(stacked, t, order);
      const auto [lo, hi] = valid_range(offsets[t], stride, depth, out_depth);
      if (lo > 0) dst.narrow(1, 0, lo).zero_();
      if (hi < out_depth) dst.narrow(1, hi, out_depth - hi).zero_();
      if (hi > lo) {
        const int64_t first = stride * lo + offsets[t];
        dst.narrow(1, lo, hi - lo)
            .copy_(v.slice(1, first, stride * (hi - 1) + offsets[t] + 1, stride));
      }
    }
    ctx->saved_data["offsets"] = offsets;
    ctx->saved_data["stride"] = stride;
    ctx->saved_data["order"] = static_cast<int64_t>(order);
    ctx->saved_data["shape"] = std::vector<int64_t>{n, c, depth, h, w};
    return stacked.view({n * out_depth, h, w, taps * c}).permute({0, 3, 1, 2});
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto offsets = ctx->saved_data["offsets"].toIntVector();
    const int64_t stride = ctx->saved_data["stride"].toInt();
    const auto order = static_cast<TapOrder>(ctx->saved_data["order"].toInt());
    const auto shape = ctx->saved_data["shape"].toIntVector();
    const int64_t n = shape[0], c = shape[1], depth = shape[2], h = shape[3], w = shape[4];
    const int64_t taps = static_cast<int64_t>(offsets.size());
    const int64_t out_depth = grads[0].size(0) / n;
    const std::vector<int64_t> stacked_shape =
        order == TapOrder::kTapMajor ? std::vector<int64_t>{n, out_depth, h, w, taps, c}
                                     : std::vector<int64_t>{n, out_depth, h, w, c, taps};
    const torch::Tensor g = grads[0].permute({0, 2, 3, 1}).contiguous().view(stacked_shape);
    torch::Tensor gv = torch::zeros({n, depth, h, w, c}, g.options());
    for (int64_t t = 0; t < taps; ++t) {
      const auto [lo, hi] = valid_range(offsets[t], stride, depth, out_depth);
      if (hi <= lo) continue;
      const int64_t first = stride * lo + offsets[t];
      gv.slice(1, first, stride * (hi - 1) + offsets[t] + 1, stride)
          .add_(tap_view(g, t, order).narrow(1, lo, hi - lo));
    }
    return {gv.permute({0, 4, 1, 2, 3}), torch::Tensor(), torch::Tensor(), torch::Tensor(),
            torch::Tensor()};
  }
};

}  // namespace

torch::Tensor volume_as_planes(const torch::Tensor& volume) {
  const int64_t n = volume.size(0), c = volume.size(1), d = volume.size(2);
  return volume.contiguous(at::MemoryFormat::ChannelsLast3d)
      .permute({0, 2, 1, 3, 4})
      .view({n * d, c, volume.size(3), volume.size(4)});
}

torch::Tensor planes_as_volume(const torch::Tensor& planes, int64_t batch) {
  const int64_t c = planes.size(1), h = planes.size(2), w = planes.size(3);
  return planes.contiguous(at::MemoryFormat::ChannelsLast)
      .view({batch, planes.size(0) / batch, c, h, w})
      .permute({0, 2, 1, 3, 4});
}

torch::Tensor gather_depth_taps(const torch::Tensor& volume, const std::vector<int64_t>& offsets,
                                int64_t stride, int64_t count, TapOrder order, int64_t first) {
  if (volume.dim() != 5 || offsets.empty() || stride < 1 || count < 1 || first < 0) {
    throw Error("gather_depth_taps: expected an N x C x D x H x W volume, taps and stride >= 1");
  }
  // Output j of a block starting at `first` reads what tap offset + stride*first reads at j.
  std::vector<int64_t> shifted = offsets;
  for (int64_t& o : shifted) o += stride * first;
  return DepthTaps::apply(volume, shifted, stride, count, order);
}

}  // namespace tristereo
