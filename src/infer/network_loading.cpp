#include "infer/network_loading.h"

#include <mutex>

#include "core/error.h"
#include "infer/bundled_data.h"
#include "io/state_dict.h"

namespace tristereo {

namespace {

TriStereoNet loaded(const NetworkLoad& load, LoadReport* report, ModelConfig* trained) {
  if (load.weights.empty()) {
    TriStereoNet fresh(load.fresh);
    fresh->eval();  // as load_network's: for inference
    if (trained) *trained = fresh->config();
    return fresh;
  }
  TriStereoNet net = load_network(load.weights, load.fresh, LoadOptions{load.partial}, report);
  const ModelConfig own = net->config();
  if (trained) *trained = own;
  if (!load.variant.empty() && load.variant != own.variant) {
    throw Error(load.weights + " holds a '" + own.variant + "' network, not --variant '" +
                load.variant + "'");
  }
  if (load.maxdisp > 0) net->set_maxdisp(load.maxdisp);
  if (load.ratio > 0 && load.ratio != own.ratio) {
    // A network of that configuration, built with it, holding the file's weights.
    ModelConfig c = net->config();
    c.ratio = load.ratio;
    TriStereoNet configured(c);
    load_state_dict(*configured, module_state_dict(*net), {}, load.weights);
    configured->eval();
    return configured;
  }
  return net;
}

}  // namespace

TriStereoNet load_inference_network(const NetworkLoad& load, LoadReport* report,
                                    ModelConfig* trained) {
  TriStereoNet net = loaded(load, report, trained);
  net->set_batch_norm_statistics(load.statistics);
  return net;
}

TriStereoNet load_inference_network(const std::string& path, int64_t maxdisp,
                                    BatchNormStatistics statistics) {
  NetworkLoad load;
  load.weights = path;
  load.maxdisp = maxdisp;
  load.statistics = statistics;
  return load_inference_network(load);
}

std::function<TriStereoNet()> load_once(std::function<TriStereoNet()> load) {
  struct Shared {
    std::function<TriStereoNet()> load;
    std::once_flag once;
    TriStereoNet net{nullptr};
  };
  auto shared = std::make_shared<Shared>();
  shared->load = std::move(load);
  return [shared] {
    std::call_once(shared->once, [&] { shared->net = shared->load(); });
    return shared->net;
  };
}

DeploymentNetworks deployment_networks(
    const std::string& weights, const std::string& pair_weights,
    const std::function<TriStereoNet(const std::string& path, const char* deployment)>& load) {
  auto from = [&load](const std::string& path, const char* deployment) {
    return path.empty() ? std::function<TriStereoNet()>()
                        : load_once([load, path, deployment] { return load(path, deployment); });
  };
  return {from(pair_weights_for(weights, pair_weights), "stereo pairs"),
          from(l_shaped_weights_for(weights), "L-shaped rigs")};
}

std::shared_ptr<Predictor> load_predictor(const NetworkFiles& files, Precision precision,
                                          const PredictorSettings& settings) {
  const std::string weights = files.weights.empty() ? bundled_weights_path() : files.weights;
  return std::make_shared<Predictor>(
      load_inference_network(weights, files.maxdisp, files.statistics), precision, settings,
      deployment_networks(files.weights, files.pair_weights,
                          [files](const std::string& path, const char*) {
                            return load_inference_network(path, files.maxdisp, files.statistics);
                          }));
}

}  // namespace tristereo
