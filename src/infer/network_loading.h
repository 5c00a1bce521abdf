#pragma once

// The networks a prediction runs, loaded from weights files as every front end loads them (the
// Python module, the ROS node): the file's own config, the range and batch-norm statistics
// asked for, and the bundled pair weights for stereo pairs where no weights were named.

#include <cstdint>
#include <memory>
#include <string>

#include "infer/predictor.h"
#include "model/batch_norm_statistics.h"
#include "model/precision.h"

namespace tristereo {

// The network `path` holds, in eval mode, run at `maxdisp` (> 0; 0: the file's own) with batch
// norm on `statistics`.
TriStereoNet load_inference_network(const std::string& path, int64_t maxdisp,
                                    BatchNormStatistics statistics);

// What a Predictor is loaded from: `weights` ("" = the bundled ones), the weights that run
// stereo pairs (pair_weights_for(weights, pair_weights)) and L-shaped rigs
// (l_shaped_weights_for(weights)).
struct NetworkFiles {
  std::string weights, pair_weights;
  int64_t maxdisp = 0;  // 0: the weights' own
  BatchNormStatistics statistics = BatchNormStatistics::kInput;
};

// A Predictor over those networks.
std::shared_ptr<Predictor> load_predictor(const NetworkFiles& files, Precision precision,
                                          const PredictorSettings& settings);

}  // namespace tristereo
