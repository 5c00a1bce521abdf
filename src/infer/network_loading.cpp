#include "infer/network_loading.h"

#include "infer/bundled_data.h"
#include "io/state_dict.h"

namespace tristereo {

TriStereoNet load_inference_network(const std::string& path, int64_t maxdisp,
                                    BatchNormStatistics statistics) {
  TriStereoNet net = load_network(path, ModelConfig{}, LoadOptions{}, nullptr);
  if (maxdisp > 0) net->set_maxdisp(maxdisp);
  net->set_batch_norm_statistics(statistics);
  return net;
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
