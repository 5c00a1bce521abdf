#include "train/training_checkpoint.h"

#include "core/error.h"
#include "io/state_dict.h"
#include "io/torch_file.h"

namespace tristereo {

namespace {

// LibTorch's Adam finds a parameter's state under this key; checkpoints store it by name.
std::string state_key(const torch::Tensor& p) {
  return c10::guts::to_string(p.unsafeGetTensorImpl());
}

}  // namespace

void write_training_checkpoint(const std::string& path, TriStereoNetImpl& net,
                               torch::optim::Adam& optimizer, const TrainPosition& pos,
                               double best_epe, WeightAverage* average) {
  // The dicts alias the parameters: the trained ones are cloned before the average swaps in.
  StateDict trained;
  if (average) {
    for (const auto& [k, t] : module_state_dict(net)) trained.emplace_back(k, t.detach().clone());
  }
  WeightAverage::Scope averaged(average);
  c10::impl::GenericDict root = checkpoint_dict(net);
  if (average) root.insert(std::string("training_model"), tensor_dict(trained));
  c10::Dict<std::string, torch::Tensor> opt;
  for (const auto& p : net.named_parameters()) {
    auto it = optimizer.state().find(state_key(p.value()));
    if (it == optimizer.state().end()) continue;
    auto& s = static_cast<torch::optim::AdamParamState&>(*it->second);
    opt.insert(p.key() + ".step", torch::tensor(s.step(), torch::kInt64));
    opt.insert(p.key() + ".exp_avg", s.exp_avg().detach().clone());
    opt.insert(p.key() + ".exp_avg_sq", s.exp_avg_sq().detach().clone());
  }
  c10::Dict<std::string, int64_t> position;
  position.insert("round", pos.round);
  position.insert("stage", pos.stage);
  position.insert("epoch", pos.epoch);
  position.insert("batch", pos.batch);
  position.insert("step", pos.step);
  root.insert(std::string("optimizer"), opt);
  root.insert(std::string("position"), position);
  root.insert(std::string("best_validation_epe"), best_epe);
  write_torch_file(path, root);
}

void read_training_checkpoint(const std::string& path, TriStereoNetImpl& net,
                              torch::optim::Adam& optimizer, TrainPosition& pos, double& best_epe,
                              WeightAverage* average) {
  const PyValuePtr root = read_torch_file(path);
  const WeightsFile weights = read_weights(*root, path);
  if (weights.config && weights.config->variant != net.config().variant) {
    throw Error(path + ": checkpoint is variant " + weights.config->variant +
                ", the config trains " + net.config().variant);
  }
  load_state_dict(net, weights.state, {}, path);
  if (average) average->reset();
  if (const auto trained = root->get("training_model")) {
    load_state_dict(net, read_tensor_dict(*trained, path), {}, path + " (training_model)");
  }
  const PyValuePtr opt = root->get("optimizer"), position = root->get("position");
  if (!opt || !position) throw Error(path + ": not a training checkpoint (no optimizer state)");
  for (const auto& p : net.named_parameters()) {
    const auto step = opt->get(p.key() + ".step"), m = opt->get(p.key() + ".exp_avg"),
               v = opt->get(p.key() + ".exp_avg_sq");
    if (!step || !m || !v) continue;
    auto state = std::make_unique<torch::optim::AdamParamState>();
    state->step(step->tensor.item<int64_t>());
    state->exp_avg(m->tensor.clone());
    state->exp_avg_sq(v->tensor.clone());
    optimizer.state()[state_key(p.value())] = std::move(state);
  }
  auto field = [&](const char* key) {
    const auto v = position->get(key);
    if (!v || v->kind != PyValue::Kind::kInt) throw Error(path + ": position lacks " + key);
    return v->i;
  };
  pos = {field("round"), field("stage"), field("epoch"), field("batch"), field("step")};
  if (const auto b = root->get("best_validation_epe"); b && b->kind == PyValue::Kind::kFloat) {
    best_epe = b->f;
  }
}

StateDict read_trained_weights(const std::string& path) {
  const PyValuePtr root = read_torch_file(path);
  if (root->kind == PyValue::Kind::kDict) {
    if (const auto trained = root->get("training_model")) {
      return read_tensor_dict(*trained, path + " (training_model)");
    }
  }
  return read_weights(*root, path).state;
}

}  // namespace tristereo
