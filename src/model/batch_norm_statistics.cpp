#include "model/batch_norm_statistics.h"

#include "core/error.h"

namespace tristereo {

BatchNormStatistics parse_batch_norm_statistics(const std::string& name) {
  if (name == "running") return BatchNormStatistics::kRunning;
  if (name == "input") return BatchNormStatistics::kInput;
  throw Error("unknown batch-norm statistics '" + name + "' (expected running or input)");
}

const char* batch_norm_statistics_name(BatchNormStatistics s) {
  return s == BatchNormStatistics::kInput ? "input" : "running";
}

InputStatisticsScope::InputStatisticsScope(torch::nn::Module& net) {
  auto keep = [&](auto& bn) {
    if (!bn.options.track_running_stats()) return;  // always normalises by its input anyway
    layers_.push_back({&bn, &bn.options.momentum(), bn.options.momentum(), bn.num_batches_tracked,
                       bn.num_batches_tracked.clone(), bn.is_training()});
    bn.options.momentum() = 0.0;  // running = 1 * running + 0 * this input's
    bn.train(true);
  };
  for (const auto& m : net.modules(/*include_self=*/true)) {
    if (auto* b2 = m->as<torch::nn::BatchNorm2dImpl>()) keep(*b2);
    if (auto* b3 = m->as<torch::nn::BatchNorm3dImpl>()) keep(*b3);
  }
}

InputStatisticsScope::~InputStatisticsScope() {
  torch::NoGradGuard no_grad;
  for (Layer& l : layers_) {
    *l.momentum = l.previous_momentum;
    l.num_batches_tracked.copy_(l.count_before);
    l.module->train(l.was_training);
  }
}

}  // namespace tristereo
