#include "model/planar_conv.h"

#include "model/volume_planes.h"

namespace tristereo {

namespace {

torch::Tensor channels_last(const torch::Tensor& weight) {
  return weight.contiguous(at::MemoryFormat::ChannelsLast);
}

}  // namespace

torch::Tensor planar_conv3d(const torch::Tensor& volume, const torch::Tensor& weight,
                            const torch::Tensor& bias, int64_t stride) {
  const int64_t n = volume.size(0), cin = volume.size(1), depth = volume.size(2);
  const int64_t cout = weight.size(0);
  const int64_t out_depth = (depth - 1) / stride + 1;
  // Stacked channel t*Cin + c is depth tap t (offset t-1) of channel c: weight [o][c][t] goes there.
  const torch::Tensor w2 = weight.permute({0, 2, 1, 3, 4}).reshape({cout, 3 * cin, 3, 3});
  const torch::Tensor taps =
      gather_depth_taps(volume, {-1, 0, 1}, stride, out_depth, TapOrder::kTapMajor);
  return planes_as_volume(torch::conv2d(taps, channels_last(w2), bias, stride, 1), n);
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
  const torch::Tensor w2 = weight.view({c, 3, 3, 3});
  const torch::Tensor taps =
      gather_depth_taps(volume, {-1, 0, 1}, 1, depth, TapOrder::kChannelMajor);
  return planes_as_volume(torch::conv2d(taps, channels_last(w2), bias, 1, 1, 1, c), n);
}

torch::Tensor planar_conv_transpose3d(const torch::Tensor& volume, const torch::Tensor& weight,
                                      const torch::Tensor& bias) {
  const int64_t n = volume.size(0), cin = volume.size(1), depth = volume.size(2),
                h = volume.size(3), w = volume.size(4);
  const int64_t cout = weight.size(1);
  // Along each axis output 2m takes input m through kernel index 1, output 2m+1 takes input m
  // through index 2 and input m+1 through index 0. With phase p and window tap a in {m, m+1},
  // kernel index kIndex[p][a] (3 is a zero appended to the kernel).
  const torch::Tensor index = torch::tensor({1, 3, 2, 0}, torch::kLong);
  torch::Tensor k = torch::constant_pad_nd(weight, {0, 1, 0, 1, 0, 1});  // Cin x Cout x 4x4x4
  k = k.index_select(2, index).index_select(3, index).index_select(4, index);
  // Cin, Cout, (pd, td), (ph, a), (pw, b) -> (pd, ph, pw, Cout) x (td, Cin) x a x b.
  k = k.view({cin, cout, 2, 2, 2, 2, 2, 2})
          .permute({2, 4, 6, 1, 3, 0, 5, 7})
          .reshape({8 * cout, 2 * cin, 2, 2});
  const torch::Tensor b = bias.defined() ? bias.repeat({8}) : bias;
  const torch::Tensor taps = gather_depth_taps(volume, {0, 1}, 1, depth, TapOrder::kTapMajor);
  // Padding 1 then dropping the first row and column: output (i+1, j+1) sees inputs [i, i+1] x
  // [j, j+1], the last pair reading the zero padding.
  const torch::Tensor y = torch::conv2d(taps, channels_last(k), b, 1, 1);
  return y.permute({0, 2, 3, 1})  // N*D x (H+1) x (W+1) x 8*Cout
      .contiguous()
      .view({n, depth, h + 1, w + 1, 2, 2, 2, cout})
      .slice(2, 1)
      .slice(3, 1)
      .permute({0, 1, 4, 2, 5, 3, 6, 7})  // n, d, pd, h, ph, w, pw, c
      .reshape({n, 2 * depth, 2 * h, 2 * w, cout})
      .permute({0, 4, 1, 2, 3});
}

}  // namespace tristereo
