#include "infer/network_loading.h"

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

std::shared_ptr<Predictor> load_predictor(const NetworkFiles& files, Precision precision,
                                          const PredictorSettings& settings) {
  const std::string weights = files.weights.empty() ? bundled_weights_path() : files.weights;
  auto predictor = std::make_shared<Predictor>(
      load_inference_network(weights, files.maxdisp, files.statistics), precision, settings);
  const std::string pair = pair_weights_for(files.weights, files.pair_weights);
  if (!pair.empty()) {
    predictor->set_pair_network_loader(
        [pair, files] { return load_inference_network(pair, files.maxdisp, files.statistics); });
  }
  const std::string l_shaped = l_shaped_weights_for(files.weights);
  if (!l_shaped.empty()) {
    predictor->set_l_shaped_network_loader([l_shaped, files] {
      return load_inference_network(l_shaped, files.maxdisp, files.statistics);
    });
  }
  return predictor;
}

}  // namespace tristereo
