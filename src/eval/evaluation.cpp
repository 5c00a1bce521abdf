#include "eval/evaluation.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <random>

#include "core/clock.h"
#include "core/error.h"
#include "data/augment.h"
#include "data/batch.h"
#include "data/hint_sampling.h"

namespace tristereo {

namespace {

// The sample as every method sees it.
Sample prepared(const Dataset& data, int64_t index, const EvaluationOptions& o) {
  Sample s = data.test_view(static_cast<size_t>(index));
  if (!s.has_ground_truth()) throw Error(s.id + ": no ground truth to evaluate against");
  if (s.rig_ratio <= 0) s.rig_ratio = o.rig_ratio;
  if (o.pair_mode) s.make_pair();
  if (o.resize != 1) s = rescale(s, o.resize);
  if (o.hint_density > 0) {
    // The same hints for every method of one sample: seeded by its index.
    std::mt19937_64 rng(static_cast<uint64_t>(index) + 1);
    HintSampling hs;
    hs.density = o.hint_density;
    hs.maxdisp = o.maxdisp;
    s.hints = sample_hints(s.disparity, hs, rng);
  }
  const cv::Mat scorable =
      (s.disparity.valid != 0) & (s.disparity.value > 0) & (s.disparity.value < o.maxdisp);
  if (cv::countNonZero(scorable) == 0) {
    // Its metrics would read 0 px over 0 pixels, and pull the mean over images down.
    throw Error(fmt::format(
        "{}: no ground-truth pixel with 0 < d < {} (an empty or unreadable disparity file, "
        "or a wrong --middlebury-scale)",
        s.id, o.maxdisp));
  }
  return s;
}

// One image's curve, and its pixels into the pool: its scored pixels with 0 < d_gt < maxdisp.
void add_image_curve(const cv::Mat& p, const cv::Mat& confidence, const DisparityMap& gt,
                     const cv::Mat& scored, double maxdisp, MethodScore& score) {
  std::vector<float> errors, confidences;
  for (int y = 0; y < p.rows; ++y) {
    for (int x = 0; x < p.cols; ++x) {
      const float d = gt.value.at<float>(y, x);
      if (!scored.at<uint8_t>(y, x) || !(d > 0 && d < maxdisp)) continue;
      errors.push_back(std::abs(p.at<float>(y, x) - d));
      confidences.push_back(confidence.at<float>(y, x));
    }
  }
  score.pool->add(errors, confidences);
  score.curves.push_back(errors.empty() ? sparsification_curve({0.f}, {0.f})
                                        : sparsification_curve(errors, confidences));
}

// Runs one method on a prepared sample and adds its score; in a sequence its flicker against
// `previous_error` (the previous frame's, undefined before the first), which it then replaces.
// With `seed`, the method's search is limited by its previous frame's (seed_range).
SampleResult score_sample(DisparityMethod& method, const Sample& prepared,
                          const EvaluationOptions& o, MethodScore& score,
                          torch::Tensor& previous_error, StreamRangeSeed* seed) {
  Sample limited;
  if (seed) {
    limited = prepared;  // the views are shared, not copied
    seed->limit(limited);
  }
  const Sample& s = seed ? limited : prepared;
  cv::Mat confidence;
  const auto t0 = std::chrono::steady_clock::now();
  cv::Mat p = method.predict(s, nullptr, score.has_confidence ? &confidence : nullptr);
  score.seconds += seconds_since(t0);
  if (seed) seed->remember(p);
  // A new mask for a sparse method (assigning an expression to a header that shares the ground
  // truth's buffer would overwrite it).
  cv::Mat scored;
  if (score.sparse) {
    p.setTo(0, confidence < o.min_confidence);
    const cv::Mat in_range = (s.disparity.value > 0) & (s.disparity.value < o.maxdisp);
    score.gt_pixels += cv::countNonZero((s.disparity.valid != 0) & in_range);
    scored = ((s.disparity.valid != 0) & (p > 0)) / 255;
  } else {
    scored = s.disparity.valid;
  }
  const MetricBreakdown b = measure_disparity(map_to_tensor(p), map_to_tensor(s.disparity.value),
                                              map_to_tensor(scored), o.maxdisp);
  score.total.add(b);
  if (o.sequence) {
    const torch::Tensor error = scored_error(map_to_tensor(p), map_to_tensor(s.disparity.value),
                                             map_to_tensor(scored), o.maxdisp);
    if (previous_error.defined()) score.flicker.add(measure_flicker(previous_error, error));
    previous_error = error;
  }
  if (score.pool) add_image_curve(p, confidence, s.disparity, scored, o.maxdisp, score);
  SampleResult r{p, finalize(b.all)};
  score.ids.push_back(s.id);
  score.per_sample.push_back(r.metrics);
  score.sample_sums.push_back(b);
  return r;
}

}  // namespace

void EvaluationOptions::validate() const {
  if (samples < 0) throw Error(fmt::format("evaluation: samples must be >= 0, got {}", samples));
  if (first < 0 || stride < 1) {
    throw Error(
        fmt::format("evaluation: need first >= 0 and stride >= 1, got {} and {}", first, stride));
  }
  if (!(resize > 0)) throw Error(fmt::format("evaluation: resize must be > 0, got {}", resize));
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    throw Error(
        fmt::format("evaluation: min_confidence must be in [0, 1], got {}", min_confidence));
  }
  if (!(hint_density >= 0 && hint_density <= 1)) {
    throw Error(fmt::format("evaluation: hint_density must be in [0, 1], got {}", hint_density));
  }
  if (!(maxdisp > 0)) throw Error(fmt::format("evaluation: maxdisp must be > 0, got {}", maxdisp));
  if (!(rig_ratio >= 0)) {
    throw Error(fmt::format("evaluation: rig_ratio must be >= 0, got {}", rig_ratio));
  }
  if (seed_range && !sequence) throw Error("evaluation: seed_range is for a sequence's frames");
}

int64_t evaluated_samples(const Dataset& data, int64_t samples) {
  const int64_t n =
      samples > 0 ? std::min<int64_t>(samples, data.size()) : static_cast<int64_t>(data.size());
  if (n == 0) throw Error("eval: the dataset is empty");
  return n;
}

DisparityMetrics mean_over_samples(const std::vector<DisparityMetrics>& v) {
  DisparityMetrics mean;
  const double n = static_cast<double>(std::max<size_t>(v.size(), 1));
  for (const DisparityMetrics& f : v) {
    mean.pixels += f.pixels;
    mean.epe += f.epe / n;
    mean.d1 += f.d1 / n;
    mean.px1 += f.px1 / n;
    mean.mre += f.mre / n;
    mean.pxre1 += f.pxre1 / n;
    mean.bad2 += f.bad2 / n;
    mean.gross += f.gross / n;
  }
  return mean;
}

DisparityMetrics MethodScore::mean_over_samples() const {
  return tristereo::mean_over_samples(per_sample);
}

std::vector<MethodScore> evaluate(const Dataset& data,
                                  const std::vector<std::unique_ptr<DisparityMethod>>& methods,
                                  const EvaluationOptions& o, const SampleCallback& on_sample) {
  o.validate();
  const int64_t n = evaluated_samples(data, o.samples);
  std::vector<MethodScore> scores;
  for (const auto& m : methods) {
    MethodScore s;
    s.name = m->name();
    s.has_confidence = m->has_confidence() && (o.sparsification || o.min_confidence > 0);
    s.sparse = o.min_confidence > 0 && s.has_confidence;
    if (s.has_confidence && o.sparsification) s.pool = std::make_shared<PooledSparsification>();
    scores.push_back(std::move(s));
  }
  std::vector<torch::Tensor> previous_errors(methods.size());  // a sequence's previous frame
  std::vector<StreamRangeSeed> seeds(o.seed_range ? methods.size() : 0);
  for (int64_t i = o.first; i < n; i += o.stride) {
    const Sample s = prepared(data, i, o);
    std::vector<SampleResult> results;
    for (size_t k = 0; k < methods.size(); ++k) {
      results.push_back(score_sample(*methods[k], s, o, scores[k], previous_errors[k],
                                     o.seed_range ? &seeds[k] : nullptr));
    }
    if (on_sample) on_sample(s, results);
  }
  return scores;
}

}  // namespace tristereo
