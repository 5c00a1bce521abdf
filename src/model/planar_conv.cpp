#include "model/planar_conv.h"

#include "model/volume_planes.h"

namespace tristereo {

namespace {

torch::Tensor channels_last(const torch::Tensor& weight) {
  return weight.contiguous(at::MemoryFormat::ChannelsLast);
}

// Output depths per block of an inference-time planar convolution.
constexpr int64_t kDepthBlock = 8;

bool needs_autograd(const torch::Tensor& volume, const torch::Tensor& weight,
                    const torch::Tensor& bias) {
  return torch::GradMode::is_enabled() && (volume.requires_grad() || weight.requires_grad() ||
                                           (bias.defined() && bias.requires_grad()));
}

// `block(d0, k)` computes output depths [scale*d0, scale*(d0+k)) as a volume. With autograd it runs
// once over all `count`; at inference a block of depths at a time, so that stacked taps (3x the
// input) never exist for the whole volume, each written straight into the output.
template <typename Block>
torch::Tensor by_depth_blocks(int64_t count, int64_t scale, bool autograd, Block block) {
  if (autograd) return block(0, count);
  torch::Tensor out;
  for (int64_t d0 = 0; d0 < count; d0 += kDepthBlock) {
    const int64_t k = std::min(kDepthBlock, count - d0);
    const torch::Tensor y = block(d0, k);
    if (!out.defined()) {
      out = torch::empty({y.size(0), y.size(1), scale * count, y.size(3), y.size(4)},
                         y.options().memory_format(at::MemoryFormat::ChannelsLast3d));
    }
    out.narrow(2, scale * d0, scale * k).copy_(y);
  }
  return out;
}

}  // namespace

torch::Tensor planar_conv3d(const torch::Tensor& volume, const torch::Tensor& weight,
                            const torch::Tensor& bias, int64_t stride) {
  const int64_t n = volume.size(0), cin = volume.size(1), depth = volume.size(2);
  const int64_t cout = weight.size(0);
  const int64_t out_depth = (depth - 1) / stride + 1;
  // Stacked channel t*Cin + c is depth tap t (offset t-1) of channel c: weight [o][c][t] goes
  // there.
  const torch::Tensor w2 =
      channels_last(weight.permute({0, 2, 1, 3, 4}).reshape({cout, 3 * cin, 3, 3}));
  const auto block = [&](int64_t d0, int64_t k) {
    const torch::Tensor taps =
        gather_depth_taps(volume, {-1, 0, 1}, stride, k, TapOrder::kTapMajor, d0);
    return planes_as_volume(torch::conv2d(taps, w2, bias, stride, 1), n);
  };
  return by_depth_blocks(out_depth, 1, needs_autograd(volume, weight, bias), block);
}

torch::Tensor planar_pointwise_conv3d(const torch::Tensor& volume, const torch::Tensor& weight,
                                      const torch::Tensor& bias) {
  const torch::Tensor w2 = weight.view({weight.size(0), weight.size(1), 1, 1});
  return planes_as_volume(torch::conv2d(volume_as_planes(volume), channels_last(w2), bias),
                          volume.size(0));
}

torch::Tensor planar_depthwise_conv3d(const torch::Tensor& volume, const torch::Tensor& weight,
                                      const torch::Tensor& bias) {
  const int64_t n = volume.size(0), c = volume.size(1), depth = volume.size(2);
  // Group c sees channels [3c, 3c+3): its three depth taps, matching weight [c][0][t].
  const torch::Tensor w2 = channels_last(weight.view({c, 3, 3, 3}));
  const auto block = [&](int64_t d0, int64_t k) {
    const torch::Tensor taps =
        gather_depth_taps(volume, {-1, 0, 1}, 1, k, TapOrder::kChannelMajor, d0);
    return planes_as_volume(torch::conv2d(taps, w2, bias, 1, 1, 1, c), n);
  };
  return by_depth_blocks(depth, 1, needs_autograd(volume, weight, bias), block);
}

torch::Tensor planar_conv_transpose3d(const torch::Tensor& volume, const torch::Tensor& weight,
                                      const torch::Tensor& bias) {
  const int64_t n = volume.size(0), cin = volume.size(1), depth = volume.size(2),
                h = volume.size(3), w = volume.size(4);
  const int64_t cout = weight.size(1);
  // Along each axis output 2m takes input m through kernel index 1, output 2m+1 takes input m
  // through index 2 and input m+1 through index 0. With phase p and window tap a in {m, m+1},
  // kernel index kIndex[p][a] (3 is a zero appended to the kernel).
  const torch::Tensor index =
      torch::tensor({1, 3, 2, 0}, torch::dtype(torch::kLong).device(weight.device()));
  torch::Tensor k = torch::constant_pad_nd(weight, {0, 1, 0, 1, 0, 1});  // Cin x Cout x 4x4x4
  k = k.index_select(2, index).index_select(3, index).index_select(4, index);
  // Cin, Cout, (pd, td), (ph, a), (pw, b) -> (pd, ph, pw, Cout) x (td, Cin) x a x b.
  k = k.view({cin, cout, 2, 2, 2, 2, 2, 2})
          .permute({2, 4, 6, 1, 3, 0, 5, 7})
          .reshape({8 * cout, 2 * cin, 2, 2});
  const torch::Tensor b = bias.defined() ? bias.repeat({8}) : bias;
  const torch::Tensor kernel = channels_last(k);
  // Input depths [m0, m0+count) give output depths [2 m0, 2 (m0+count)).
  const auto block = [&](int64_t m0, int64_t count) {
    const torch::Tensor taps = gather_depth_taps(volume, {0, 1}, 1, count, TapOrder::kTapMajor, m0);
    // Padding 1 then dropping the first row and column: output (i+1, j+1) sees inputs [i, i+1] x
    // [j, j+1], the last pair reading the zero padding.
    const torch::Tensor y = torch::conv2d(taps, kernel, b, 1, 1);
    return y
        .permute({0, 2, 3, 1})  // N*count x (H+1) x (W+1) x 8*Cout
        .contiguous()
        .view({n, count, h + 1, w + 1, 2, 2, 2, cout})
        .slice(2, 1)
        .slice(3, 1)
        .permute({0, 1, 4, 2, 5, 3, 6, 7})  // n, d, pd, h, ph, w, pw, c
        .reshape({n, 2 * count, 2 * h, 2 * w, cout})
        .permute({0, 4, 1, 2, 3});
  };
  return by_depth_blocks(depth, 2, needs_autograd(volume, weight, bias), block);
}

}  // namespace tristereo
