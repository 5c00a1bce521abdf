#pragma once

// The networks a prediction runs, loaded from weights files as every front end loads them (the
// Python module, the ROS node): the file's own config, the range and batch-norm statistics
// asked for, and the bundled pair weights for stereo pairs where no weights were named.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "infer/predictor.h"
#include "io/state_dict.h"
#include "model/batch_norm_statistics.h"
#include "model/precision.h"

namespace tristereo {

// How a front end asks for a network: the file's own configuration, and what it overrides.
struct NetworkLoad {
  std::string weights;   // "": a freshly initialised network of `fresh` (export, tests)
  ModelConfig fresh;     // a fresh network's, and a plain PyTorch file's (it has none)
  std::string variant;   // "" or the variant the file must hold (else an Error naming both)
  int64_t maxdisp = 0;   // > 0: run at this range (the weights serve any)
  double ratio = 0;      // > 0: the ratio calls without a rig run at, and a checkpoint records
  bool partial = false;  // load the tensors that match, report the rest
  BatchNormStatistics statistics = BatchNormStatistics::kInput;
};

// The one network loader of every front end (the command line, the Python module, the ROS
// node): the network `load` names, in eval mode, configured as it asks; what loaded into
// `report` and the file's own configuration into `trained` where given.
TriStereoNet load_inference_network(const NetworkLoad& load, LoadReport* report = nullptr,
                                    ModelConfig* trained = nullptr);
// The same for a weights file at `maxdisp` (> 0; 0: the file's own) with batch norm on
// `statistics`.
TriStereoNet load_inference_network(const std::string& path, int64_t maxdisp,
                                    BatchNormStatistics statistics);

// `load` run by the first call only (from any thread), its network returned to every call: a
// loader that several Predictors share loads once.
std::function<TriStereoNet()> load_once(std::function<TriStereoNet()> load);

// The deployments' networks of `weights` ("" = the bundled ones) for every front end: stereo
// pairs on pair_weights_for(weights, pair_weights), L-shaped rigs on l_shaped_weights_for(weights),
// each read by `load(path, deployment)` (deployment: "stereo pairs", "L-shaped rigs") at its
// first sample, once (load_once); none where no file is named or bundled.
DeploymentNetworks deployment_networks(
    const std::string& weights, const std::string& pair_weights,
    const std::function<TriStereoNet(const std::string& path, const char* deployment)>& load);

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
