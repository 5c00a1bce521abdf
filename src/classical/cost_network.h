#pragma once

// tri-sgm's learned matching cost: a small siamese feature network (3 x 3 convolutions on the
// grey view, ReLU between them, unit-length outputs; MC-CNN-fast's design, Zbontar & LeCun,
// JMLR 2016) run once per view, and a pair's cost at a shift the dissimilarity 1 - <f_L, f_O> of
// the Left pixel's features and the other view's. It takes census's place in tri_sgm_cost, so the
// aggregation, selection and filters stay tri-sgm's. scripts/train_matching_cost.py trains it.
//
// One dispatch point between the reference (plain loops in double, the oracle) and the fast
// kernel (tiles of 16 columns by 8 output channels in vector registers): CostNetworkKernel.

#include <vector>

#include <opencv2/core.hpp>

namespace tristereo {

struct CostNetwork {
  // A 3 x 3 convolution: weight outputs x (inputs * 9) (input-major, then row, then column),
  // bias 1 x outputs, CV_32FC1; the first layer takes one input (the grey view).
  struct Layer {
    cv::Mat weight, bias;
    int inputs() const { return weight.cols / 9; }
    int outputs() const { return weight.rows; }
  };
  std::vector<Layer> layers;
  int channels() const { return layers.empty() ? 0 : layers.back().outputs(); }
  // The view's border grows by this much (replicated) before the unpadded convolutions, so that
  // every pixel has features.
  int margin() const { return static_cast<int>(layers.size()); }
  void validate() const;  // throws Error naming the layer whose shapes do not chain
};

enum class CostNetworkKernel { kReference, kFast };

// Every pixel's features, unit length (all zero where the network gives none): row y's channel c
// is the `width` floats at row(y) + c * width.
struct CostFeatures {
  int height = 0, width = 0, channels = 0;
  std::vector<float> data;
  const float* row(int y) const { return data.data() + size_t(y) * channels * width; }
  float* row(int y) { return data.data() + size_t(y) * channels * width; }
};

// The network's input: the grey view (CV_8UC1) less its mean over its deviation (at least one
// grey level), so that a gain or offset between the cameras does not reach the features.
cv::Mat standardised_grey(const cv::Mat& grey);

// The features of a grey view (CV_8UC1) on `threads` threads.
CostFeatures cost_features(const CostNetwork& network, const cv::Mat& grey, int threads,
                           CostNetworkKernel kernel = CostNetworkKernel::kFast);

// The pair cost of a similarity s (in [-1, 1]) on tri-sgm's scale: round(scale * (1 - s)),
// at most 63.
inline int learned_pair_cost(float similarity, float scale) {
  const float c = scale * (1.0f - similarity) + 0.5f;
  return c >= 63.0f ? 63 : c <= 0.0f ? 0 : static_cast<int>(c);
}

}  // namespace tristereo
