#include "infer/predictor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

#include "core/clock.h"
#include "core/error.h"
#include "core/image_limits.h"
#include "core/interruption.h"
#include "core/threads.h"
#include "data/batch.h"
#include "infer/matcher_agreement.h"
#include "infer/memory_estimate.h"
#include "infer/sample_matcher.h"

namespace tristereo {

std::shared_ptr<Predictor::LazyNetwork> Predictor::lazy(const std::function<TriStereoNet()>& load) {
  if (!load) return nullptr;
  auto n = std::make_shared<LazyNetwork>();
  n->load = load;
  return n;
}

Predictor::Predictor(TriStereoNet net, Precision precision, const PredictorSettings& settings,
                     const DeploymentNetworks& deployments)
    : net_(std::move(net)),
      pair_(lazy(deployments.pair)),
      l_shaped_(lazy(deployments.l_shaped)),
      precision_(precision),
      settings_(settings) {
  settings_.validate();
}

void Predictor::check_network(const TriStereoNetImpl& other, const char* which) const {
  if (other.config().maxdisp != net_->config().maxdisp) {
    throw Error(std::string("the ") + which + " network's maxdisp (" +
                std::to_string(other.config().maxdisp) + ") differs from the network's (" +
                std::to_string(net_->config().maxdisp) + ")");
  }
}

TriStereoNetImpl& Predictor::network_for(const Sample& sample) {
  const bool pair = sample.binocular && pair_;
  LazyNetwork* own = pair ? pair_.get() : sample.l_shaped() ? l_shaped_.get() : nullptr;
  if (!own) return *net_;
  std::call_once(own->loaded, [this, own, pair] {
    TriStereoNet net = own->load();
    check_network(*net, pair ? "pair" : "L-shaped");
    own->net = std::move(net);
  });
  return *own->net;
}

cv::Mat Predictor::sample_hints(const Sample& sample, TriSgmResult* matcher) const {
  switch (settings_.hints.source) {
    case HintSource::kNone:
      return {};
    case HintSource::kSample:
      if (sample.hints.empty()) throw Error("sample '" + sample.id + "' has no hints");
      if (sample.hints.size() != sample.size() || sample.hints.type() != CV_32FC1) {
        throw Error("sample '" + sample.id + "': hints must be one float per Left pixel");
      }
      return sample.hints;
    case HintSource::kTriSgm:
      return tri_sgm_hints(sample, ratio_of(sample), static_cast<int>(net_->config().maxdisp),
                           settings_.hints.min_confidence, tool_threads(), matcher);
  }
  return {};
}

cv::Mat Predictor::run_network(const Sample& sample, double scale, const cv::Mat& hints,
                               cv::Mat* confidence, double* prepare) {
  const auto t0 = std::chrono::steady_clock::now();
  const Batch b = make_batch({sample});
  const torch::Tensor h =
      hints.empty() ? torch::Tensor()
                    : map_to_tensor(scale_hints(hints, scale, sample.size())).unsqueeze(0);
  *prepare += seconds_since(t0);
  TriStereoNetImpl& net = network_for(sample);
  const double ratio = ratio_of(sample);
  PrecisionScope scope(precision_);
  // In eval mode, whatever the net's mode.
  // An L-shaped rig's Top stands in the batch's middle slot, its volume built along columns.
  const RigLayout layout = sample.l_shaped() ? RigLayout::kLShaped : RigLayout::kInline;
  if (confidence) {
    const auto p =
        net.predict_with_confidence(b.left, b.middle, b.right, settings_.confidence_radius * scale,
                                    settings_.estimate_radius, h, ratio, layout);
    *confidence = tensor_to_mat(p.confidence[0]);
    return tensor_to_mat(p.disparity[0]);
  }
  return tensor_to_mat(
      net.predict(b.left, b.middle, b.right, settings_.estimate_radius, h, ratio, layout)[0]);
}

double Predictor::upscale_factor(const cv::Mat& disparity, cv::Size size, double budget) const {
  if (settings_.upscale_target == 0) return 1;
  std::vector<float> d(disparity.begin<float>(), disparity.end<float>());
  auto p99 = d.begin() + static_cast<std::ptrdiff_t>(d.size() * 99 / 100);
  std::nth_element(d.begin(), p99, d.end());
  const double maxdisp = static_cast<double>(net_->config().maxdisp);
  double f = std::min(settings_.upscale_target * maxdisp / std::max(1.0, static_cast<double>(*p99)),
                      kMaxUpscale);
  f = std::min(f, std::sqrt(kMaxUpscaledPixels / size.area()));
  // In steps of 1/8, so that estimates a hair apart (a uint8 and a float copy of one image) give
  // the same factor and the same upscaled size.
  f = std::floor(f * 8) / 8;
  // No larger than a run that fits the memory budget.
  while (budget > 0 && f >= kMinUpscale &&
         network_peak_bytes(f * f * size.area(), net_->config().maxdisp) > budget) {
    f -= 0.125;
  }
  return f >= kMinUpscale ? f : 1;
}

double Predictor::check_size_and_memory(const Sample& sample, double budget) const {
  if (sample.left.cols < kMinSide || sample.left.rows < kMinSide) {
    throw Error(fmt::format(
        "sample '{}': {}x{} views are below the network's smallest, {}x{} (its coarsest cost "
        "cell); use larger views or --method tri-sgm",
        sample.id, sample.left.cols, sample.left.rows, kMinSide, kMinSide));
  }
  const double first = network_peak_bytes(sample.left.size().area(), net_->config().maxdisp);
  check_memory(first, budget,
               fmt::format("the network on {}x{} at maxdisp {}", sample.left.cols, sample.left.rows,
                           net_->config().maxdisp),
               "give a lower --maxdisp or smaller images, or run --method tri-sgm");
  return first;
}

TriSgmResult Predictor::matcher_before_network(const Sample& sample, cv::Mat* hints) const {
  TriSgmResult matcher;
  *hints = sample_hints(sample, &matcher);
  // The agreement's tri-sgm before the network where the hints did not run it: its disparity
  // decides the upscaling, so that the network runs once.
  if (matcher.disparity.empty() && settings_.agreement.enabled() && settings_.upscale_target > 0) {
    matcher = tri_sgm_on(sample,
                         agreement_matcher_options(sample, static_cast<int>(net_->config().maxdisp),
                                                   ratio_of(sample), tool_threads()));
  }
  return matcher;
}

cv::Mat Predictor::run_upscaled(const Sample& sample, double f, const cv::Mat& hints,
                                cv::Mat* confidence, double* prepare) {
  Sample big = sample;
  for (cv::Mat* view : {&big.left, &big.middle, &big.right, &big.top}) {
    if (!view->empty()) cv::resize(*view, *view, cv::Size(), f, f, cv::INTER_CUBIC);
  }
  if (sample.binocular) big.make_pair();
  cv::Mat out;
  cv::resize(run_network(big, f, hints, confidence, prepare), out, sample.left.size(), 0, 0,
             cv::INTER_AREA);
  out /= f;
  if (confidence) cv::resize(*confidence, *confidence, out.size(), 0, 0, cv::INTER_AREA);
  return out;
}

cv::Mat Predictor::predict(const Sample& sample, PredictTimes* times, cv::Mat* confidence,
                           const std::function<void()>& between_stages) {
  check_image_side(sample.left.cols, sample.left.rows, sample.id);  // the matcher's limits
  const auto stage_done = [&] {
    if (between_stages) between_stages();
  };
  // The same check before each of the network's layers: one upscaled run can take minutes.
  InterruptionScope interruptible(between_stages);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  double prepare = 0;
  // The refinement takes its sources by the confidence and the agreement's veto needs it, whether
  // or not the caller wants it.
  cv::Mat own_confidence;
  if (!confidence && ((settings_.refinement.enabled() && settings_.refinement.min_confidence > 0) ||
                      settings_.agreement.vetoes())) {
    confidence = &own_confidence;
  }
  const double budget = memory_budget_bytes(settings_.max_memory_mb);
  const double first = check_size_and_memory(sample, budget);
  cv::Mat hints;
  const TriSgmResult matcher = matcher_before_network(sample, &hints);
  prepare += seconds_since(t0);
  stage_done();
  // The factor from tri-sgm's disparity where it ran (the 99th percentile of both agreed to the
  // factor's 1/8 on 35 of 39 training views at 0.35, 0.5 and 1x: docs/pipeline.md), else from
  // the network's own first estimate, which a factor above 1 then runs again.
  const bool from_matcher = !matcher.disparity.empty();
  double f = from_matcher ? upscale_factor(matcher.disparity, sample.left.size(), budget) : 1;
  cv::Mat out;
  if (f == 1) {
    out = run_network(sample, 1.0, hints, confidence, &prepare);
    stage_done();
    if (!from_matcher) f = upscale_factor(out, sample.left.size(), budget);
  }
  if (f > 1) {
    out = run_upscaled(sample, f, hints, confidence, &prepare);
    stage_done();
  }
  const auto t1 = clock::now();
  // The confidence stays that of the network's own estimate.
  if (settings_.refinement.enabled()) {
    out = weighted_median_refine(out, sample.left, settings_.refinement,
                                 confidence ? *confidence : cv::Mat());
    stage_done();
  }
  if (settings_.agreement.enabled()) {
    const cv::Mat network_confidence = confidence ? *confidence : cv::Mat();
    out = from_matcher
              ? take_agreeing(out, matcher.disparity, agreement_for(sample, settings_.agreement),
                              matcher.confidence, network_confidence, sample.left)
              : agree_with_matcher(sample, out, static_cast<int>(net_->config().maxdisp),
                                   ratio_of(sample), settings_.agreement, tool_threads(),
                                   network_confidence);
  }
  if (times) {
    times->prepare = prepare;
    times->network = std::chrono::duration<double>(t1 - t0).count() - prepare;
    times->refine = seconds_since(t1);
    times->total = seconds_since(t0);
    times->upscale = f;
    times->memory_estimate =
        f > 1 ? network_peak_bytes(f * f * sample.left.size().area(), net_->config().maxdisp)
              : first;
  }
  return out;
}

}  // namespace tristereo
