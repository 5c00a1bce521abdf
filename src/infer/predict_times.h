#pragma once

namespace tristereo {

// Seconds spent in each stage of one prediction (refine: the weighted median and the matcher's
// agreement), the factor its views were upscaled by, and its estimated peak memory; every
// disparity method fills it.
struct PredictTimes {
  double prepare = 0, network = 0, refine = 0, total = 0;
  double upscale = 1;
  double memory_estimate = 0;  // bytes at the peak of the largest network run, estimated
};

}  // namespace tristereo
