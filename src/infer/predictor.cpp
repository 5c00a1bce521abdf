#include "infer/predictor.h"

#include <chrono>

#include "core/error.h"
#include "data/batch.h"

namespace tristereo {

Predictor::Predictor(TriStereoNet net, Precision precision)
    : Predictor(net, precision, net->config().ratio) {}

Predictor::Predictor(TriStereoNet net, Precision precision, double triple_ratio)
    : net_(std::move(net)), precision_(precision), ratio_(triple_ratio) {}

void Predictor::set_confidence_radius(double radius) {
  if (!(radius > 0)) throw Error("the confidence radius must be positive");
  confidence_radius_ = radius;
}

void Predictor::set_refinement(const WeightedMedianOptions& refinement) {
  refinement.validate();
  refinement_ = refinement;
}

cv::Mat Predictor::predict(const Sample& sample, PredictTimes* times, cv::Mat* confidence) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const Batch b = make_batch({sample});
  net_->set_ratio(sample.binocular ? 1.0 : ratio_);
  const auto t1 = clock::now();
  torch::Tensor disp;
  {
    PrecisionScope scope(precision_);
    // In eval mode, whatever the net's mode.
    if (confidence) {
      const auto p = net_->predict_with_confidence(b.left, b.middle, b.right, confidence_radius_);
      disp = p.disparity;
      *confidence = tensor_to_mat(p.confidence[0]);
    } else {
      disp = net_->predict(b.left, b.middle, b.right);
    }
  }
  cv::Mat out = tensor_to_mat(disp[0]);
  const auto t2 = clock::now();
  // The confidence stays that of the network's own estimate.
  if (refinement_.enabled()) out = weighted_median_refine(out, sample.left, refinement_);
  const auto t3 = clock::now();
  if (times) {
    times->prepare = std::chrono::duration<double>(t1 - t0).count();
    times->network = std::chrono::duration<double>(t2 - t1).count();
    times->refine = std::chrono::duration<double>(t3 - t2).count();
    times->total = std::chrono::duration<double>(t3 - t0).count();
  }
  return out;
}

}  // namespace tristereo
