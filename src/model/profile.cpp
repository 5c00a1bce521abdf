#include "model/profile.h"

#include "core/error.h"

namespace tristereo {

namespace {
bool is_operation(const std::string& scope) {
  return scope == "cost_volume" || scope == "alignment" || scope == "regression";
}
}  // namespace

NetworkProfile profile_network(TriStereoNetImpl& net, int64_t height, int64_t width) {
  if (height <= 0 || width <= 0 || height % 16 != 0 || width % 16 != 0) {
    throw Error("profile: height and width must be positive multiples of 16, got " +
                std::to_string(height) + "x" + std::to_string(width));
  }
  const bool was_training = net.is_training();
  net.eval();
  torch::NoGradGuard no_grad;
  const auto zeros = torch::zeros({1, 3, height, width});
  MacCounter counter;
  net.forward(zeros, zeros, zeros);
  net.train(was_training);

  NetworkProfile profile;
  const auto modules = net.named_modules();
  auto params_of = [&](const std::string& scope) -> int64_t {
    int64_t n = 0;
    if (const auto* m = modules.find(scope)) {
      for (const auto& p : (*m)->parameters()) n += p.numel();
    }
    return n;
  };
  for (const auto& [scope, tally] : counter.per_scope()) {
    if (is_operation(scope)) {
      profile.operations.emplace_back(scope, tally);
      continue;
    }
    profile.modules.push_back({scope, params_of(scope), tally});
    profile.layers.macs_thop += tally.macs_thop;
    profile.layers.macs += tally.macs;
  }
  for (const auto& [name, n] : inference_parameter_counts(net)) profile.params += n;
  profile.all = counter.total();
  return profile;
}

}  // namespace tristereo
