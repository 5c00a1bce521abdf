#include "model/disparity_head.h"

#include <algorithm>
#include <cmath>

#include "model/mac_counter.h"
#include "model/stage_scope.h"

namespace tristereo {

namespace F = torch::nn::functional;

ClassifierImpl::ClassifierImpl(int64_t c) {
  conv_bn_ = register_module("0", ConvBn3d(ConvOptions{c, c, 3, 1, 1}));
  to_cost_ = register_module("2", make_conv3d(ConvOptions{c, 1, 3, 1, 1}));
}

torch::Tensor ClassifierImpl::forward(const torch::Tensor& volume) {
  const torch::Tensor x = relu_of_fresh(conv_bn_->forward(volume));
  torch::Tensor cost =
      conv3d(x, to_cost_->weight, {}, ConvOptions{x.size(1), 1, 3, 1, 1}, kernel_path());
  MacCounter::record_conv(to_cost_->weight, cost);
  return cost;
}

torch::Tensor linear_upsampling_matrix(int64_t levels, int64_t maxdisp) {
  torch::Tensor u = torch::zeros({maxdisp, levels}, torch::kFloat64);
  auto a = u.accessor<double, 2>();
  const double scale = static_cast<double>(levels) / static_cast<double>(maxdisp);
  for (int64_t k = 0; k < maxdisp; ++k) {
    // torch's area_pixel_compute_source_index without align_corners, clamped at 0.
    const double src = std::max(0.0, scale * (static_cast<double>(k) + 0.5) - 0.5);
    const int64_t i0 = std::min(static_cast<int64_t>(src), levels - 1);
    const int64_t i1 = std::min(i0 + 1, levels - 1);
    const double t = src - static_cast<double>(i0);
    a[k][i0] += 1.0 - t;
    a[k][i1] += t;
  }
  return u;
}

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

constexpr int64_t kBlock = 4096;  // pixels per block: a block's maxdisp logits stay in cache

// Soft-argmin over depth-upsampled logits, P x levels -> P, blockwise: the P x maxdisp logits and
// probabilities exist one block at a time, forward and backward (which recomputes them).
class UpsampledSoftArgmin : public torch::autograd::Function<UpsampledSoftArgmin> {
 public:
  // up: maxdisp x levels linear-upsampling matrix.
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& pixels,
                               const torch::Tensor& up) {
    ctx->save_for_backward({pixels, up});
    const torch::Tensor up_t = up.t();
    const torch::Tensor levels = torch::arange(up.size(0), pixels.options());
    torch::Tensor out = torch::empty({pixels.size(0)}, pixels.options());
    for (int64_t p = 0; p < pixels.size(0); p += kBlock) {
      const int64_t n = std::min(kBlock, pixels.size(0) - p);
      const torch::Tensor prob = torch::softmax(pixels.narrow(0, p, n).mm(up_t), 1);
      out.narrow(0, p, n).copy_(prob.mv(levels));
    }
    return out;
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &pixels = saved[0], &up = saved[1];
    const torch::Tensor up_t = up.t(), g = grads[0].contiguous();
    const torch::Tensor levels = torch::arange(up.size(0), pixels.options());
    torch::Tensor grad = torch::empty_like(pixels);
    for (int64_t p = 0; p < pixels.size(0); p += kBlock) {
      const int64_t n = std::min(kBlock, pixels.size(0) - p);
      const torch::Tensor prob = torch::softmax(pixels.narrow(0, p, n).mm(up_t), 1);
      const torch::Tensor out = prob.mv(levels).unsqueeze(1);
      // d out / d logit_k = p_k (k - out); then back through the upsampling matrix.
      const torch::Tensor d_logits =
          prob * (levels.unsqueeze(0) - out) * g.narrow(0, p, n).unsqueeze(1);
      grad.narrow(0, p, n).copy_(d_logits.mm(up));
    }
    return {grad, torch::Tensor()};
  }
};

// The type the upsampled distribution is computed in: float32 (float64 for float64 costs), also
// under bf16 autocast.
torch::ScalarType distribution_type(const torch::Tensor& cost) {
  return cost.scalar_type() == torch::kFloat64 ? torch::kFloat64 : torch::kFloat32;
}

// B x 1 x levels x h x w costs bilinearly upsampled in (h, w): (B * height * width) x levels,
// in the distribution's type.
torch::Tensor upsampled_pixels(const torch::Tensor& cost, int64_t height, int64_t width) {
  const int64_t levels = cost.size(2);
  // Levels as channels, channels-last: the bilinear result is B x H x W x levels in memory.
  const torch::Tensor c =
      cost.squeeze(1).to(distribution_type(cost)).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor hw = F::interpolate(c, F::InterpolateFuncOptions()
                                                 .size(std::vector<int64_t>{height, width})
                                                 .mode(torch::kBilinear)
                                                 .align_corners(false));
  return hw.permute({0, 2, 3, 1}).reshape({-1, levels});
}

}  // namespace

torch::Tensor regress_disparity_fast(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                     int64_t width) {
  // In float32 also under bf16 autocast: the soft-argmin's accuracy lives in the softmax.
  c10::impl::ExcludeDispatchKeyGuard no_autocast(c10::DispatchKey::AutocastCPU);
  const torch::Tensor pixels = upsampled_pixels(cost, height, width);
  const torch::Tensor up = linear_upsampling_matrix(cost.size(2), maxdisp).to(pixels.options());
  return UpsampledSoftArgmin::apply(pixels, up).view({cost.size(0), height, width});
}

namespace {

// Values per pixel of the upsampled distribution, without autograd, in float32 (float64 for
// float64 costs) also under bf16 autocast: `of(prob, p, n)` gives pixels p .. p + n - 1's
// `values` values (n x values, or n where one) from their probabilities (n x maxdisp), one block
// at a time. B x height x width (x values where more than one), float32.
template <typename Of>
torch::Tensor per_pixel_of_distribution(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                        int64_t width, const Of& of, int64_t values = 1) {
  torch::NoGradGuard no_grad;
  c10::impl::ExcludeDispatchKeyGuard no_autocast(c10::DispatchKey::AutocastCPU);
  const torch::Tensor pixels = upsampled_pixels(cost, height, width);
  const torch::Tensor up_t =
      linear_upsampling_matrix(cost.size(2), maxdisp).to(pixels.options()).t();
  torch::Tensor out = torch::empty({pixels.size(0), values}, pixels.options());
  for (int64_t p = 0; p < pixels.size(0); p += kBlock) {
    const int64_t n = std::min(kBlock, pixels.size(0) - p);
    const torch::Tensor prob = torch::softmax(pixels.narrow(0, p, n).mm(up_t), 1);
    out.narrow(0, p, n).copy_(of(prob, p, n).view({n, values}));
  }
  out = out.view({cost.size(0), height, width, values}).to(torch::kFloat32);
  return values == 1 ? out.squeeze(3) : out;
}

// The levels 0 .. maxdisp - 1 as a 1 x maxdisp row in the distribution's type, made once for all
// blocks.
torch::Tensor distribution_levels(const torch::Tensor& cost, int64_t maxdisp) {
  return torch::arange(maxdisp, cost.options().dtype(distribution_type(cost))).unsqueeze(0);
}

// The probability mass of `prob` (n x maxdisp) within `radius` of `d` (n x 1).
torch::Tensor mass_within(const torch::Tensor& prob, const torch::Tensor& levels,
                          const torch::Tensor& d, double radius) {
  return (prob * ((levels - d).abs() <= radius)).sum(1);
}

// The offsets -floor(r) .. floor(r) of the levels within `radius` of an integer mode (1 x k,
// long), made once for all blocks.
torch::Tensor mode_offsets(const torch::Tensor& cost, double radius, int64_t maxdisp) {
  const int64_t reach = std::min(static_cast<int64_t>(std::floor(radius)), maxdisp - 1);
  return torch::arange(-reach, reach + 1, cost.options().dtype(torch::kLong)).unsqueeze(0);
}

// The mean of `prob` (n x maxdisp) over the levels at `offsets` from its most probable one:
// n x 1. Gathered rather than masked, so that the pass over all levels is the softmax's and the
// argmax's only.
torch::Tensor mean_near_mode(const torch::Tensor& prob, const torch::Tensor& offsets) {
  const int64_t maxdisp = prob.size(1);
  const torch::Tensor level = prob.argmax(1, /*keepdim=*/true) + offsets;
  const torch::Tensor inside = (level >= 0) & (level < maxdisp);
  const torch::Tensor near = prob.gather(1, level.clamp(0, maxdisp - 1)) * inside;
  // The mode's own mass is in `near`, so the sum is never 0.
  return (near * level.to(prob.dtype())).sum(1, /*keepdim=*/true) / near.sum(1, true);
}

}  // namespace

torch::Tensor disparity_confidence(const torch::Tensor& cost, const torch::Tensor& disparity,
                                   int64_t maxdisp, double radius) {
  const torch::Tensor levels = distribution_levels(cost, maxdisp);
  const torch::Tensor d = disparity.to(levels.scalar_type()).reshape({-1, 1});
  return per_pixel_of_distribution(cost, maxdisp, disparity.size(1), disparity.size(2),
                                   [&](const torch::Tensor& prob, int64_t p, int64_t n) {
                                     return mass_within(prob, levels, d.narrow(0, p, n), radius);
                                   });
}

torch::Tensor disparity_near_mode(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                  int64_t width, double radius) {
  StageScope scope("regression");  // in the regression's place: the profile's stages stay
  MacCounter::record_other(cost.size(0) * maxdisp * height * width);
  const torch::Tensor offsets = mode_offsets(cost, radius, maxdisp);
  return per_pixel_of_distribution(
      cost, maxdisp, height, width,
      [&](const torch::Tensor& prob, int64_t, int64_t) { return mean_near_mode(prob, offsets); });
}

std::pair<torch::Tensor, torch::Tensor> disparity_near_mode_with_confidence(
    const torch::Tensor& cost, int64_t maxdisp, int64_t height, int64_t width,
    double estimate_radius, double confidence_radius) {
  StageScope scope("regression");
  MacCounter::record_other(cost.size(0) * maxdisp * height * width);
  const torch::Tensor offsets = mode_offsets(cost, estimate_radius, maxdisp);
  const torch::Tensor levels = distribution_levels(cost, maxdisp);
  const torch::Tensor both = per_pixel_of_distribution(
      cost, maxdisp, height, width,
      [&](const torch::Tensor& prob, int64_t, int64_t) {
        const torch::Tensor d = mean_near_mode(prob, offsets);
        // The confidence of the estimate as the caller gets it (float32), as
        // disparity_confidence would compute it from that.
        const torch::Tensor as_returned = d.to(torch::kFloat32).to(prob.dtype());
        const torch::Tensor mass = mass_within(prob, levels, as_returned, confidence_radius);
        return torch::cat({d, mass.unsqueeze(1)}, 1);
      },
      2);
  return {both.select(3, 0).contiguous(), both.select(3, 1).contiguous()};
}

torch::Tensor regress_disparity(const torch::Tensor& cost, int64_t maxdisp, int64_t height,
                                int64_t width, KernelPath path) {
  StageScope scope("regression");  // upsampling, softmax and soft-argmin
  MacCounter::record_other(cost.size(0) * maxdisp * height * width);
  return path == KernelPath::kReference ? regress_disparity_reference(cost, maxdisp, height, width)
                                        : regress_disparity_fast(cost, maxdisp, height, width);
}

torch::Tensor regress_disparity_reference(const torch::Tensor& cost, int64_t maxdisp,
                                          int64_t height, int64_t width) {
  torch::Tensor up = F::interpolate(cost, F::InterpolateFuncOptions()
                                              .size(std::vector<int64_t>{maxdisp, height, width})
                                              .mode(torch::kTrilinear)
                                              .align_corners(false));
  torch::Tensor prob = torch::softmax(up.squeeze(1), 1);
  torch::Tensor levels = torch::arange(maxdisp, prob.options()).view({1, maxdisp, 1, 1});
  return (prob * levels).sum(1);
}

}  // namespace tristereo
