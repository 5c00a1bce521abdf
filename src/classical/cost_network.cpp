#include "classical/cost_network.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/parallel.h"

namespace tristereo {

void CostNetwork::validate() const {
  if (layers.empty()) throw Error("cost network: no layers");
  int inputs = 1;
  for (size_t i = 0; i < layers.size(); ++i) {
    const Layer& l = layers[i];
    const std::string at = "cost network layer " + std::to_string(i) + ": ";
    if (l.weight.type() != CV_32FC1 || l.bias.type() != CV_32FC1 || l.weight.cols % 9 != 0) {
      throw Error(at + "expected a float weight of outputs x (inputs * 9) and a float bias");
    }
    if (l.inputs() != inputs) {
      throw Error(at + "takes " + std::to_string(l.inputs()) + " inputs, the layer before gives " +
                  std::to_string(inputs));
    }
    if (l.bias.rows != 1 || l.bias.cols != l.outputs()) {
      throw Error(at + "the bias must have one entry per output (" + std::to_string(l.outputs()) +
                  ")");
    }
    inputs = l.outputs();
  }
}

cv::Mat standardised_grey(const cv::Mat& grey) {
  CV_Assert(grey.type() == CV_8UC1);
  cv::Scalar mean, deviation;
  cv::meanStdDev(grey, mean, deviation);
  cv::Mat out;
  grey.convertTo(out, CV_32F, 1.0 / std::max(deviation[0], 1.0),
                 -mean[0] / std::max(deviation[0], 1.0));
  return out;
}

namespace {

// Planes of one layer's activations: channel c's row y at data + (c * height + y) * width.
struct Planes {
  int channels = 0, height = 0, width = 0;
  std::vector<float> data;
  Planes(int c, int h, int w) : channels(c), height(h), width(w), data(size_t(c) * h * w) {}
  float* row(int c, int y) { return data.data() + (size_t(c) * height + y) * width; }
  const float* row(int c, int y) const { return data.data() + (size_t(c) * height + y) * width; }
};

// The plain definition, in double: out(o, y, x) = bias(o) + sum over i, ky, kx of
// weight(o, i, ky, kx) * in(i, y + ky, x + kx), ReLU unless last.
Planes conv_reference(const Planes& in, const CostNetwork::Layer& l, bool relu) {
  Planes out(l.outputs(), in.height - 2, in.width - 2);
  for (int o = 0; o < out.channels; ++o)
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) {
        double s = l.bias.at<float>(0, o);
        for (int i = 0; i < in.channels; ++i)
          for (int ky = 0; ky < 3; ++ky)
            for (int kx = 0; kx < 3; ++kx)
              s += double(l.weight.at<float>(o, i * 9 + ky * 3 + kx)) * in.row(i, y + ky)[x + kx];
        out.row(o, y)[x] = static_cast<float>(relu ? std::max(s, 0.0) : s);
      }
  return out;
}

// kOut output channels over kTile columns of one output row: the accumulators stay in vector
// registers, and each input value loaded serves kOut multiply-adds. `w` holds the block's
// weights tap-major (w[t * kOut + j]: tap t = input * 9 + row * 3 + column, output o0 + j).
constexpr int kTile = 16;
using Tile = float __attribute__((vector_size(kTile * sizeof(float))));
template <int kOut>
inline __attribute__((always_inline)) void conv_tile(const Planes& in, const float* __restrict w,
                                                     const float* bias, int y, int x0, bool relu,
                                                     float* const* out_rows) {
  Tile acc[kOut];
  for (int j = 0; j < kOut; ++j) acc[j] = Tile{} + bias[j];
  for (int i = 0; i < in.channels; ++i)
    for (int ky = 0; ky < 3; ++ky) {
      const float* r = in.row(i, y + ky) + x0;
      for (int kx = 0; kx < 3; ++kx, w += kOut) {
        Tile v;
        std::memcpy(&v, r + kx, sizeof v);  // unaligned
        for (int j = 0; j < kOut; ++j) acc[j] += w[j] * v;
      }
    }
  for (int j = 0; j < kOut; ++j) {
    if (relu) acc[j] = acc[j] > 0 ? acc[j] : Tile{};
    std::memcpy(out_rows[j] + x0, &acc[j], sizeof(Tile));
  }
}

// One output row's channels o0 .. o0 + kOut - 1, tile by tile (the last tile ends at the row's
// end, overlapping the one before where the width is no multiple of kTile; rows narrower than a
// tile take the scalar loop).
template <int kOut>
inline __attribute__((always_inline)) void conv_row_block(const Planes& in,
                                                          const std::vector<float>& w,
                                                          const float* bias, int o0, int y,
                                                          bool relu, Planes& out) {
  float* rows[kOut];
  for (int j = 0; j < kOut; ++j) rows[j] = out.row(o0 + j, y);
  const int width = out.width;
  if (width < kTile) {
    for (int j = 0; j < kOut; ++j)
      for (int x = 0; x < width; ++x) {
        float s = bias[j];
        for (int t = 0; t < in.channels * 9; ++t)
          s += w[size_t(t) * kOut + j] * in.row(t / 9, y + t % 9 / 3)[x + t % 3];
        rows[j][x] = relu ? std::max(s, 0.0f) : s;
      }
    return;
  }
  for (int x0 = 0;; x0 += kTile) {
    x0 = std::min(x0, width - kTile);
    conv_tile<kOut>(in, w.data(), bias, y, x0, relu, rows);
    if (x0 == width - kTile) break;
  }
}

// A layer's weights for the fast kernel: blocks of 8 output channels (then 4, then 1), each
// tap-major.
struct BlockedWeights {
  struct Block {
    int first, size;
    std::vector<float> weight, bias;
  };
  std::vector<Block> blocks;
  explicit BlockedWeights(const CostNetwork::Layer& l) {
    const int taps = l.inputs() * 9;
    for (int o = 0; o < l.outputs();) {
      const int n = l.outputs() - o >= 8 ? 8 : l.outputs() - o >= 4 ? 4 : 1;
      Block b{o, n, std::vector<float>(size_t(taps) * n), std::vector<float>(n)};
      for (int j = 0; j < n; ++j) {
        b.bias[j] = l.bias.at<float>(0, o + j);
        for (int t = 0; t < taps; ++t) b.weight[size_t(t) * n + j] = l.weight.at<float>(o + j, t);
      }
      blocks.push_back(std::move(b));
      o += n;
    }
  }
};

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void conv_row(
    const Planes& in, const BlockedWeights& bw, int y, bool relu, Planes& out) {
  for (const auto& b : bw.blocks) {
    if (b.size == 8) conv_row_block<8>(in, b.weight, b.bias.data(), b.first, y, relu, out);
    if (b.size == 4) conv_row_block<4>(in, b.weight, b.bias.data(), b.first, y, relu, out);
    if (b.size == 1) conv_row_block<1>(in, b.weight, b.bias.data(), b.first, y, relu, out);
  }
}

Planes conv_fast(const Planes& in, const CostNetwork::Layer& l, bool relu, int threads) {
  Planes out(l.outputs(), in.height - 2, in.width - 2);
  const BlockedWeights bw(l);
  parallel_for(out.height, threads,
               [&](int64_t y) { conv_row(in, bw, static_cast<int>(y), relu, out); });
  return out;
}

}  // namespace

CostFeatures cost_features(const CostNetwork& network, const cv::Mat& grey, int threads,
                           CostNetworkKernel kernel) {
  network.validate();
  const int m = network.margin();
  cv::Mat padded;
  cv::copyMakeBorder(standardised_grey(grey), padded, m, m, m, m, cv::BORDER_REPLICATE);
  Planes x(1, padded.rows, padded.cols);
  for (int y = 0; y < padded.rows; ++y) std::copy_n(padded.ptr<float>(y), padded.cols, x.row(0, y));
  for (size_t i = 0; i < network.layers.size(); ++i) {
    const bool relu = i + 1 < network.layers.size();
    x = kernel == CostNetworkKernel::kReference ? conv_reference(x, network.layers[i], relu)
                                                : conv_fast(x, network.layers[i], relu, threads);
  }
  CostFeatures f{grey.rows, grey.cols, x.channels, {}};
  f.data.resize(size_t(f.height) * f.channels * f.width);
  parallel_for(f.height, threads, [&](int64_t yy) {
    const int y = static_cast<int>(yy), w = f.width, c = f.channels;
    std::vector<float> norm(w, 0.0f);
    for (int k = 0; k < c; ++k) {
      const float* s = x.row(k, y);
      for (int i = 0; i < w; ++i) norm[i] += s[i] * s[i];
    }
    // Unit length; a pixel whose features all vanish keeps zeros (similarity 0 to everything).
    for (int i = 0; i < w; ++i) norm[i] = norm[i] > 1e-12f ? 1.0f / std::sqrt(norm[i]) : 0.0f;
    for (int k = 0; k < c; ++k) {
      const float* s = x.row(k, y);
      float* d = f.row(y) + size_t(k) * w;
      for (int i = 0; i < w; ++i) d[i] = s[i] * norm[i];
    }
  });
  return f;
}

}  // namespace tristereo
