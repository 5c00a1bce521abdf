#pragma once

// Evaluation as a library: every method of a list on each sample of a dataset, scored on the
// same pixels (0 < d_gt < maxdisp where the ground truth is valid), with the samples prepared
// alike for all (pair mode, resizing, ground-truth hints). `tristereo eval` prints and writes what
// this returns; the trainer's validation scores its network with it.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "data/datasets.h"
#include "infer/disparity_method.h"
#include "metrics/disparity_metrics.h"
#include "metrics/sparsification.h"
#include "metrics/temporal_flicker.h"

namespace tristereo {

struct EvaluationOptions {
  int64_t samples = 0;  // the first N samples (0: all)
  int64_t first = 0;    // of those, every `stride`-th from `first` (a rank's share)
  int64_t stride = 1;
  bool pair_mode = false;  // triples fed as stereo pairs (R as M): the binocular deployment
  double resize = 1;       // views and ground truth resized (disparities with them) by this
  // > 0: the methods with a confidence are scored on their pixels at least this confident only
  // (tri-sgm unfilled), with their share of the ground truth's pixels.
  double min_confidence = 0;
  // > 0: the sample's hints are its ground truth's pixels at this density, drawn the same for
  // every method of a sample (seeded by its index): `--hints ground-truth`.
  double hint_density = 0;
  double maxdisp = 192;  // pixels with 0 < d_gt < maxdisp are scored
  // The sparsification curves of the methods with a confidence; false: their confidence is not
  // asked for (less work, as a trainer's validation wants).
  bool sparsification = true;
  // The samples are a sequence's frames, in order: each method's flicker between consecutive
  // frames (metrics/temporal_flicker.h).
  bool sequence = false;
  // The rig ratio of samples that name none (Sample::rig_ratio; 0: each method's own).
  double rig_ratio = 0;
  // A sequence's classical searches each cover what the method's previous frame needed
  // (StreamRangeSeed; the network searches its whole range whatever the limit).
  bool seed_range = false;

  void validate() const;  // throws Error naming the bad field
};

// What one method scored.
struct MethodScore {
  std::string name;
  bool has_confidence = false;
  bool sparse = false;    // scored on its confident estimates only (min_confidence)
  int64_t gt_pixels = 0;  // sparse: pixels with ground truth in range (the share's denominator)
  MetricBreakdown total;  // all scored pixels of all samples
  std::vector<std::string> ids;                // per sample
  std::vector<DisparityMetrics> per_sample;    // per sample
  std::vector<MetricBreakdown> sample_sums;    // per sample: `total` is their sum, in order
  std::vector<SparsificationCurve> curves;     // per sample, with a confidence
  std::shared_ptr<PooledSparsification> pool;  // all samples' pixels as one ranking
  double seconds = 0;                          // in predict, all samples
  FlickerSums flicker;                         // sequence: over all consecutive frames

  DisparityMetrics mean_over_samples() const;  // each image weighs the same
};

// One method's result on one sample, for a caller's per-image files or pages.
struct SampleResult {
  cv::Mat disparity;  // what was scored (sparse methods: 0 where not confident)
  DisparityMetrics metrics;
};

// Every method on each sample, in order; after each sample `on_sample` (when given) sees it and
// the methods' results in the order of `methods`.
using SampleCallback =
    std::function<void(const Sample& sample, const std::vector<SampleResult>& results)>;
std::vector<MethodScore> evaluate(const Dataset& data,
                                  const std::vector<std::unique_ptr<DisparityMethod>>& methods,
                                  const EvaluationOptions& options,
                                  const SampleCallback& on_sample = {});

// How many of the dataset's samples an evaluation reads: the first `samples` (0: all); throws
// Error where the dataset is empty.
int64_t evaluated_samples(const Dataset& data, int64_t samples);

// The mean over samples of per-sample metrics (their pixel counts summed).
DisparityMetrics mean_over_samples(const std::vector<DisparityMetrics>& metrics);

}  // namespace tristereo
