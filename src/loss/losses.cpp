#include "loss/losses.h"

namespace tristereo {

namespace F = torch::nn::functional;

torch::Tensor huber_loss(const torch::Tensor& pred, const torch::Tensor& target,
                         const torch::Tensor& valid, double delta) {
  const torch::Tensor mask = valid.to(pred.dtype());
  const torch::Tensor e = (pred - target).abs();
  const torch::Tensor per_pixel = torch::where(e < delta, 0.5 * e * e, delta * (e - 0.5 * delta));
  return (per_pixel * mask).sum() / mask.sum().clamp_min(1.0);
}

namespace {

// Samples `image` at (x - dx * disparity, y - dy * disparity): one of the two warps below.
torch::Tensor warp_along(const torch::Tensor& image, const torch::Tensor& disparity, double dx,
                         double dy, torch::Tensor* inside) {
  const int64_t b = image.size(0), h = image.size(2), w = image.size(3);
  const auto opts = disparity.options();
  const torch::Tensor xs = torch::arange(w, opts).view({1, 1, w}).expand({b, h, w});
  const torch::Tensor ys = torch::arange(h, opts).view({1, h, 1}).expand({b, h, w});
  const torch::Tensor x_src = xs - dx * disparity, y_src = ys - dy * disparity;
  // grid_sample with align_corners=true maps -1 and 1 to the first and last pixel centres.
  const torch::Tensor gx = 2.0 * x_src / std::max<int64_t>(w - 1, 1) - 1.0;
  const torch::Tensor gy = 2.0 * y_src / std::max<int64_t>(h - 1, 1) - 1.0;
  const torch::Tensor grid = torch::stack({gx, gy}, 3);
  if (inside) *inside = (x_src >= 0) & (x_src <= w - 1) & (y_src >= 0) & (y_src <= h - 1);
  return F::grid_sample(image, grid.to(image.dtype()),
                        F::GridSampleFuncOptions()
                            .mode(torch::kBilinear)
                            .padding_mode(torch::kZeros)
                            .align_corners(true));
}

}  // namespace

torch::Tensor warp_by_disparity(const torch::Tensor& image, const torch::Tensor& disparity,
                                double scale, torch::Tensor* inside) {
  return warp_along(image, disparity, scale, 0.0, inside);
}

torch::Tensor warp_by_vertical_disparity(const torch::Tensor& image, const torch::Tensor& disparity,
                                         double scale, torch::Tensor* inside) {
  return warp_along(image, disparity, 0.0, scale, inside);
}

torch::Tensor ssim_3x3(const torch::Tensor& x, const torch::Tensor& y) {
  constexpr double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  auto pad = [](const torch::Tensor& t) {
    return F::pad(t, F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect));
  };
  auto pool = [&](const torch::Tensor& t) {
    return F::avg_pool2d(pad(t), F::AvgPool2dFuncOptions(3).stride(1));
  };
  const torch::Tensor mx = pool(x), my = pool(y);
  const torch::Tensor sx = pool(x * x) - mx * mx, sy = pool(y * y) - my * my,
                      sxy = pool(x * y) - mx * my;
  return ((2 * mx * my + c1) * (2 * sxy + c2)) / ((mx * mx + my * my + c1) * (sx + sy + c2));
}

torch::Tensor photometric_loss(const torch::Tensor& image, const torch::Tensor& reconstruction,
                               const torch::Tensor& mask, double alpha) {
  const torch::Tensor dssim = ((1 - ssim_3x3(image, reconstruction)) / 2).clamp(0, 1);
  const torch::Tensor l1 = (image - reconstruction).abs();
  const torch::Tensor per_pixel = (alpha * dssim + (1 - alpha) * l1).mean(1);
  const torch::Tensor m = mask.to(per_pixel.dtype());
  return (per_pixel * m).sum() / m.sum().clamp_min(1.0);
}

torch::Tensor smoothness_loss(const torch::Tensor& disparity, const torch::Tensor& image) {
  using torch::indexing::Slice;
  const torch::Tensor d = disparity.unsqueeze(1);
  const torch::Tensor dx = (d.index({Slice(), Slice(), Slice(), Slice(1, torch::indexing::None)}) -
                            d.index({Slice(), Slice(), Slice(), Slice(torch::indexing::None, -1)}))
                               .abs();
  const torch::Tensor dy = (d.index({Slice(), Slice(), Slice(1, torch::indexing::None)}) -
                            d.index({Slice(), Slice(), Slice(torch::indexing::None, -1)}))
                               .abs();
  const torch::Tensor ix =
      (image.index({Slice(), Slice(), Slice(), Slice(1, torch::indexing::None)}) -
       image.index({Slice(), Slice(), Slice(), Slice(torch::indexing::None, -1)}))
          .abs()
          .mean(1, true);
  const torch::Tensor iy = (image.index({Slice(), Slice(), Slice(1, torch::indexing::None)}) -
                            image.index({Slice(), Slice(), Slice(torch::indexing::None, -1)}))
                               .abs()
                               .mean(1, true);
  return (dx * torch::exp(-ix)).mean() + (dy * torch::exp(-iy)).mean();
}

}  // namespace tristereo
