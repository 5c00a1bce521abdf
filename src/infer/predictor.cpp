#include "infer/predictor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "data/batch.h"

namespace tristereo {

Predictor::Predictor(TriStereoNet net, Precision precision)
    : Predictor(net, precision, net->config().ratio) {}

Predictor::Predictor(TriStereoNet net, Precision precision, double triple_ratio)
    : net_(std::move(net)), precision_(precision), ratio_(triple_ratio) {}

void Predictor::set_pair_network(TriStereoNet pair) {
  if (pair->config().maxdisp != net_->config().maxdisp) {
    throw Error("the pair network's maxdisp (" + std::to_string(pair->config().maxdisp) +
                ") differs from the network's (" + std::to_string(net_->config().maxdisp) + ")");
  }
  pair_net_ = std::move(pair);
}

void Predictor::set_confidence_radius(double radius) {
  if (!(radius > 0)) throw Error("the confidence radius must be positive");
  confidence_radius_ = radius;
}

void Predictor::set_estimate_radius(double radius) {
  if (!(radius >= 0)) throw Error("the estimate radius must be 0 (off) or positive");
  estimate_radius_ = radius;
}

void Predictor::set_refinement(const WeightedMedianOptions& refinement) {
  refinement.validate();
  refinement_ = refinement;
}

void Predictor::check_upscale_target(double target) {
  if (!(target == 0 || (target > 0 && target <= 1))) {
    throw Error("the upscale target must be 0 (off) or in (0, 1]");
  }
}

void Predictor::set_matcher_agreement(const MatcherAgreement& agreement) {
  agreement.validate();
  agreement_ = agreement;
}

void Predictor::set_hints(const HintOptions& hints) {
  hints.validate();
  hints_ = hints;
}

cv::Mat Predictor::sample_hints(const Sample& sample, TriSgmResult* matcher) const {
  switch (hints_.source) {
    case HintSource::kNone:
      return {};
    case HintSource::kSample:
      if (sample.hints.empty()) throw Error("sample '" + sample.id + "' has no hints");
      if (sample.hints.size() != sample.size() || sample.hints.type() != CV_32FC1) {
        throw Error("sample '" + sample.id + "': hints must be one float per Left pixel");
      }
      return sample.hints;
    case HintSource::kTriSgm:
      return tri_sgm_hints(sample, sample.binocular ? 1.0 : ratio_,
                           static_cast<int>(net_->config().maxdisp), hints_.min_confidence,
                           at::get_num_threads(), matcher);
  }
  return {};
}

void Predictor::set_upscale_target(double target) {
  check_upscale_target(target);
  upscale_target_ = target;
}

cv::Mat Predictor::run_network(const Sample& sample, double scale, const cv::Mat& hints,
                               cv::Mat* confidence, double* prepare) {
  const auto t0 = std::chrono::steady_clock::now();
  const Batch b = make_batch({sample});
  const torch::Tensor h =
      hints.empty() ? torch::Tensor()
                    : map_to_tensor(scale_hints(hints, scale, sample.size())).unsqueeze(0);
  *prepare += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  TriStereoNetImpl& net = sample.binocular && has_pair_network() ? *pair_net_ : *net_;
  net.set_ratio(sample.binocular ? 1.0 : ratio_);
  PrecisionScope scope(precision_);
  // In eval mode, whatever the net's mode.
  if (confidence) {
    const auto p = net.predict_with_confidence(b.left, b.middle, b.right,
                                               confidence_radius_ * scale, estimate_radius_, h);
    *confidence = tensor_to_mat(p.confidence[0]);
    return tensor_to_mat(p.disparity[0]);
  }
  return tensor_to_mat(net.predict(b.left, b.middle, b.right, estimate_radius_, h)[0]);
}

double Predictor::upscale_factor(const cv::Mat& disparity, cv::Size size) const {
  if (upscale_target_ == 0) return 1;
  std::vector<float> d(disparity.begin<float>(), disparity.end<float>());
  auto p99 = d.begin() + static_cast<std::ptrdiff_t>(d.size() * 99 / 100);
  std::nth_element(d.begin(), p99, d.end());
  const double maxdisp = static_cast<double>(net_->config().maxdisp);
  double f =
      std::min(upscale_target_ * maxdisp / std::max(1.0, static_cast<double>(*p99)), kMaxUpscale);
  f = std::min(f, std::sqrt(kMaxUpscaledPixels / size.area()));
  // In steps of 1/8, so that estimates a hair apart (a uint8 and a float copy of one image) give
  // the same factor and the same upscaled size.
  f = std::floor(f * 8) / 8;
  return f >= kMinUpscale ? f : 1;
}

cv::Mat Predictor::predict(const Sample& sample, PredictTimes* times, cv::Mat* confidence) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  double prepare = 0;
  // The refinement takes its sources by the confidence, whether or not the caller wants it.
  cv::Mat own_confidence;
  if (!confidence && refinement_.enabled() && refinement_.min_confidence > 0) {
    confidence = &own_confidence;
  }
  TriSgmResult matcher;
  const cv::Mat hints = sample_hints(sample, &matcher);
  prepare += std::chrono::duration<double>(clock::now() - t0).count();
  cv::Mat out = run_network(sample, 1.0, hints, confidence, &prepare);
  const double f = upscale_factor(out, sample.left.size());
  if (f > 1) {
    Sample big = sample;
    for (cv::Mat* view : {&big.left, &big.middle, &big.right}) {
      cv::resize(*view, *view, cv::Size(), f, f, cv::INTER_CUBIC);
    }
    if (sample.middle.data == sample.right.data) big.middle = big.right;  // a stereo pair
    cv::resize(run_network(big, f, hints, confidence, &prepare), out, sample.left.size(), 0, 0,
               cv::INTER_AREA);
    out /= f;
    if (confidence) cv::resize(*confidence, *confidence, out.size(), 0, 0, cv::INTER_AREA);
  }
  const auto t1 = clock::now();
  // The confidence stays that of the network's own estimate.
  if (refinement_.enabled()) {
    out =
        weighted_median_refine(out, sample.left, refinement_, confidence ? *confidence : cv::Mat());
  }
  if (agreement_.enabled()) {
    out = matcher.disparity.empty()
              ? agree_with_matcher(sample, out, sample.binocular ? 1.0 : ratio_, agreement_,
                                   at::get_num_threads())
              : take_agreeing(out, matcher.disparity, agreement_, matcher.confidence);
  }
  const auto t2 = clock::now();
  if (times) {
    times->prepare = prepare;
    times->network = std::chrono::duration<double>(t1 - t0).count() - prepare;
    times->refine = std::chrono::duration<double>(t2 - t1).count();
    times->total = std::chrono::duration<double>(t2 - t0).count();
    times->upscale = f;
  }
  return out;
}

}  // namespace tristereo
