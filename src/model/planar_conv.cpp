#include "model/planar_conv.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <vector>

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

// One output row of the depthwise 3x3x3 convolution on channels-last-3d memory: out[x][c] =
// bias[c] + the sum over the row's taps (the in-bounds (depth, height) neighbours, `rows`) and
// x - 1, x, x + 1 of w[tap][c] * in[x'][c]; sums in float (double for double volumes). kC > 0:
// the channels known when compiled (guided addition's 32), which keeps the sums in registers.
template <int64_t kC, typename T, typename Acc>
inline __attribute__((always_inline)) void depthwise_row(const T* const* rows, const int* taps,
                                                         int count, const Acc* w, const Acc* bias,
                                                         int64_t width, int64_t c, Acc* acc,
                                                         T* out) {
  if constexpr (kC > 0) c = kC;
  for (int64_t x = 0; x < width; ++x) {
    Acc local[kC > 0 ? kC : 1];
    Acc* __restrict a = kC > 0 ? local : acc;
    for (int64_t k = 0; k < c; ++k) a[k] = bias[k];
    const int lo = x > 0 ? -1 : 0, hi = x + 1 < width ? 1 : 0;
    for (int i = 0; i < count; ++i) {
      for (int e = lo; e <= hi; ++e) {
        const T* __restrict in = rows[i] + (x + e) * c;
        const Acc* __restrict wk = w + (taps[i] * 3 + e + 1) * c;
        for (int64_t k = 0; k < c; ++k) a[k] += wk[k] * static_cast<Acc>(in[k]);
      }
    }
    for (int64_t k = 0; k < c; ++k) out[x * c + k] = static_cast<T>(a[k]);
  }
}

#define TRISTEREO_DEPTHWISE_ROW(T, Acc)                                                \
  __attribute__((target_clones("avx512f", "avx2", "default"))) void depthwise_row_of(  \
      const T* const* rows, const int* taps, int count, const Acc* w, const Acc* bias, \
      int64_t width, int64_t c, Acc* acc, T* out) {                                    \
    if (c == 32) {                                                                     \
      depthwise_row<32>(rows, taps, count, w, bias, width, c, acc, out);               \
    } else {                                                                           \
      depthwise_row<0>(rows, taps, count, w, bias, width, c, acc, out);                \
    }                                                                                  \
  }
TRISTEREO_DEPTHWISE_ROW(float, float)
TRISTEREO_DEPTHWISE_ROW(at::BFloat16, float)
TRISTEREO_DEPTHWISE_ROW(double, double)
#undef TRISTEREO_DEPTHWISE_ROW

// The depthwise convolution at inference, row by row on the tool's threads, into a fresh
// channels-last-3d volume (against the stacked taps of the planar form: 3x the input written and
// read again by a grouped 2D convolution).
template <typename T, typename Acc>
torch::Tensor depthwise_by_rows(const torch::Tensor& volume, const torch::Tensor& weight,
                                const torch::Tensor& bias) {
  const torch::Tensor v = volume.contiguous(at::MemoryFormat::ChannelsLast3d);
  const int64_t n = v.size(0), c = v.size(1), depth = v.size(2), height = v.size(3),
                width = v.size(4);
  const auto acc_type = c10::CppTypeToScalarType<Acc>::value;
  // [tap][c], tap = (dd * 3 + dh) * 3 + dw over offsets -1, 0, 1.
  const torch::Tensor w = weight.to(acc_type).view({c, 27}).t().contiguous();
  const torch::Tensor b =
      bias.defined() ? bias.to(acc_type).contiguous() : torch::zeros({c}, w.options());
  torch::Tensor out =
      torch::empty_like(v, v.options().memory_format(at::MemoryFormat::ChannelsLast3d));
  const T* in = v.data_ptr<T>();
  T* o = out.data_ptr<T>();
  const Acc* wp = w.data_ptr<Acc>();
  const Acc* bp = b.data_ptr<Acc>();
  const int64_t row = width * c, plane = height * row, image = depth * plane;
  at::parallel_for(0, n * depth * height, 1, [&](int64_t begin, int64_t end) {
    std::vector<Acc> acc(static_cast<size_t>(c));
    for (int64_t r = begin; r < end; ++r) {
      const int64_t i = r / (depth * height), d = r / height % depth, y = r % height;
      const T* rows[9];
      int taps[9], count = 0;
      for (int dd = -1; dd <= 1; ++dd) {
        for (int dh = -1; dh <= 1; ++dh) {
          if (d + dd < 0 || d + dd >= depth || y + dh < 0 || y + dh >= height) continue;
          rows[count] = in + i * image + (d + dd) * plane + (y + dh) * row;
          taps[count++] = (dd + 1) * 3 + dh + 1;
        }
      }
      depthwise_row_of(rows, taps, count, wp, bp, width, c, acc.data(),
                       o + i * image + d * plane + y * row);
    }
  });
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
  const bool autograd = needs_autograd(volume, weight, bias);
  if (!autograd && volume.device().is_cpu()) {
    switch (volume.scalar_type()) {
      case at::kFloat:
        return depthwise_by_rows<float, float>(volume, weight, bias);
      case at::kBFloat16:
        return depthwise_by_rows<at::BFloat16, float>(volume, weight, bias);
      case at::kDouble:
        return depthwise_by_rows<double, double>(volume, weight, bias);
      default:
        break;
    }
  }
  const int64_t n = volume.size(0), c = volume.size(1), depth = volume.size(2);
  // Group c sees channels [3c, 3c+3): its three depth taps, matching weight [c][0][t].
  const torch::Tensor w2 = channels_last(weight.view({c, 3, 3, 3}));
  const auto block = [&](int64_t d0, int64_t k) {
    const torch::Tensor taps =
        gather_depth_taps(volume, {-1, 0, 1}, 1, k, TapOrder::kChannelMajor, d0);
    return planes_as_volume(torch::conv2d(taps, w2, bias, 1, 1, 1, c), n);
  };
  return by_depth_blocks(depth, 1, autograd, block);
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
