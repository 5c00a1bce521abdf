#include "model/cost_volume.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <vector>

#include "core/error.h"
#include "model/mac_counter.h"
#include "model/stage_scope.h"

namespace tristereo {

namespace {

// The volume by LibTorch's operators: what autograd differentiates (training), and the
// reference layout's formulation.
torch::Tensor volume_by_operators(const torch::Tensor& ref, const torch::Tensor& target,
                                  int64_t levels, int64_t groups, at::MemoryFormat layout) {
  const int64_t batch = ref.size(0), channels = ref.size(1), height = ref.size(2),
                width = ref.size(3);
  // Row-contiguous features (the fast path's are channels-last): the slices below then read
  // contiguous runs and the group mean reduces over an outer axis, which vectorises. Each level
  // is written into the volume in place (no list of slices stacked afterwards: half the memory).
  const torch::Tensor r = ref.contiguous(), t = target.contiguous();
  // empty + zero_: torch::zeros drops the options' memory format (the volume came out
  // contiguous and each consumer converted it, one volume copy).
  torch::Tensor volume =
      torch::empty({batch, groups, levels, height, width}, r.options().memory_format(layout))
          .zero_();
  for (int64_t d = 0; d < std::min(levels, width); ++d) {
    const torch::Tensor product = r.narrow(3, d, width - d) * t.narrow(3, 0, width - d);
    volume.select(2, d)
        .narrow(3, d, width - d)
        .copy_(product.view({batch, groups, channels / groups, height, width - d}).mean(2));
  }
  return volume;
}

// One image row's features, group-interleaved: out[x][k][g] = f[b][g * per + k][y][x], so that
// the groups' sums below run over contiguous g.
template <typename T, typename Acc>
void interleave_row(const T* f, at::IntArrayRef strides, int64_t b, int64_t y, int64_t width,
                    int64_t groups, int64_t per, Acc* out) {
  for (int64_t x = 0; x < width; ++x) {
    const T* px = f + b * strides[0] + y * strides[2] + x * strides[3];
    Acc* o = out + x * groups * per;
    for (int64_t g = 0; g < groups; ++g) {
      for (int64_t k = 0; k < per; ++k)
        o[k * groups + g] = static_cast<Acc>(px[(g * per + k) * strides[1]]);
    }
  }
}

// One level of one row: out[x][g] = the mean over k of r[x][k][g] * t[x - d][k][g] for x >= d,
// on rows interleaved as above. kGroups, kPer > 0: those sizes known when compiled (the paper's
// 40 groups of 8 channels), which unrolls the sums into whole vectors.
template <typename Acc, int64_t kGroups = 0, int64_t kPer = 0>
inline __attribute__((always_inline)) void level_row(const Acc* __restrict r,
                                                     const Acc* __restrict t, int64_t d,
                                                     int64_t width, int64_t groups, int64_t per,
                                                     Acc* __restrict out) {
  if constexpr (kGroups > 0) groups = kGroups, per = kPer;
  const Acc inv = Acc(1) / static_cast<Acc>(per);
  const int64_t channels = groups * per;
  for (int64_t x = d; x < width; ++x) {
    Acc* o = out + x * groups;
    const Acc* a = r + x * channels;
    const Acc* c = t + (x - d) * channels;
    for (int64_t g = 0; g < groups; ++g) o[g] = a[g] * c[g];
    for (int64_t k = 1; k < per; ++k) {
      for (int64_t g = 0; g < groups; ++g) o[g] += a[k * groups + g] * c[k * groups + g];
    }
    for (int64_t g = 0; g < groups; ++g) o[g] *= inv;
  }
}

__attribute__((target_clones("avx512f", "avx2", "default"))) void level_row_of(
    const float* r, const float* t, int64_t d, int64_t width, int64_t groups, int64_t per,
    float* out) {
  if (groups == 40 && per == 8) {
    level_row<float, 40, 8>(r, t, d, width, groups, per, out);
  } else {
    level_row(r, t, d, width, groups, per, out);
  }
}

__attribute__((target_clones("avx512f", "avx2", "default"))) void level_row_of(
    const double* r, const double* t, int64_t d, int64_t width, int64_t groups, int64_t per,
    double* out) {
  level_row(r, t, d, width, groups, per, out);
}

// The volume, channels-last-3d (B x D x H x W x groups in memory), row by row on the tool's
// threads: for each pixel and level one pass over the channels, sums in float (double for
// double features), against the operators' product, mean and copy per level.
template <typename T, typename Acc>
void correlate_rows(const torch::Tensor& ref, const torch::Tensor& target, int64_t levels,
                    int64_t groups, torch::Tensor& volume) {
  const int64_t batch = ref.size(0), channels = ref.size(1), height = ref.size(2),
                width = ref.size(3), per = channels / groups;
  const T* r = ref.data_ptr<T>();
  const T* t = target.data_ptr<T>();
  T* v = volume.data_ptr<T>();
  const int64_t plane = height * width * groups;  // one level of one image
  at::parallel_for(0, batch * height, 1, [&](int64_t begin, int64_t end) {
    std::vector<Acc> rows(static_cast<size_t>(3 * width * channels));
    Acc* rr = rows.data();
    Acc* tr = rr + width * channels;
    Acc* level = tr + width * channels;  // width x groups sums of one level
    for (int64_t row = begin; row < end; ++row) {
      const int64_t b = row / height, y = row % height;
      interleave_row(r, ref.strides(), b, y, width, groups, per, rr);
      interleave_row(t, target.strides(), b, y, width, groups, per, tr);
      for (int64_t d = 0; d < levels; ++d) {
        T* out = v + (b * levels + d) * plane + y * width * groups;
        const int64_t first = std::min(d, width) * groups;
        std::fill(out, out + first, T(0));
        level_row_of(rr, tr, d, width, groups, per, level);
        for (int64_t i = first; i < width * groups; ++i) out[i] = static_cast<T>(level[i]);
      }
    }
  });
}

}  // namespace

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
  if (ref.scalar_type() != target.scalar_type()) {
    throw Error("groupwise_correlation_volume: features of two types");
  }
  StageScope scope("cost_volume");
  int64_t products = 0;
  for (int64_t d = 0; d < std::min(levels, width); ++d)
    products += batch * channels * height * (width - d);
  MacCounter::record_other(products);
  const bool differentiate =
      at::GradMode::is_enabled() && (ref.requires_grad() || target.requires_grad());
  if (path == KernelPath::kReference || differentiate || !ref.device().is_cpu()) {
    return volume_by_operators(ref, target, levels, groups,
                               path == KernelPath::kFast ? at::MemoryFormat::ChannelsLast3d
                                                         : at::MemoryFormat::Contiguous);
  }
  torch::Tensor volume =
      torch::empty({batch, groups, levels, height, width},
                   ref.options().memory_format(at::MemoryFormat::ChannelsLast3d));
  switch (ref.scalar_type()) {
    case at::kDouble:
      correlate_rows<double, double>(ref, target, levels, groups, volume);
      break;
    case at::kFloat:
      correlate_rows<float, float>(ref, target, levels, groups, volume);
      break;
    case at::kBFloat16:
      correlate_rows<at::BFloat16, float>(ref, target, levels, groups, volume);
      break;
    default:
      return volume_by_operators(ref, target, levels, groups, at::MemoryFormat::ChannelsLast3d);
  }
  return volume;
}

torch::Tensor vertical_correlation_volume(const torch::Tensor& ref, const torch::Tensor& target,
                                          int64_t levels, int64_t groups, KernelPath path) {
  if (ref.dim() != 4 || ref.sizes() != target.sizes()) {
    throw Error("vertical_correlation_volume: expected two B x C x H x W features of one shape");
  }
  const auto turned = [](const torch::Tensor& f) { return f.transpose(2, 3).flip(3); };
  const torch::Tensor volume =
      groupwise_correlation_volume(turned(ref), turned(target), levels, groups, path);
  // B x G x D x W x H back to B x G x D x H x W, in the layout the horizontal volume has.
  return volume.flip(4).transpose(3, 4).contiguous(
      path == KernelPath::kFast ? at::MemoryFormat::ChannelsLast3d : at::MemoryFormat::Contiguous);
}

}  // namespace tristereo
