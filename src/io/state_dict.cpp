#include "io/state_dict.h"

#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "io/torch_file.h"

namespace tristereo {

namespace {

constexpr const char* kFormat = "tristereo";
constexpr int64_t kFormatVersion = 1;

std::string shape_string(const torch::Tensor& t) { return c10::str(t.sizes()); }

void collect(torch::nn::Module& module, const std::string& prefix, StateDict& out) {
  for (const auto& p : module.named_parameters(/*recurse=*/false)) {
    out.emplace_back(prefix + p.key(), p.value());
  }
  for (const auto& b : module.named_buffers(/*recurse=*/false)) {
    out.emplace_back(prefix + b.key(), b.value());
  }
  for (const auto& child : module.named_children()) {
    collect(*child.value(), prefix + child.key() + ".", out);
  }
}

// The dict of tensors inside a loaded file.
const PyValue& find_tensor_dict(const PyValue& root, const std::string& path) {
  if (root.kind != PyValue::Kind::kDict) {
    throw Error(path + ": expected a dict of tensors (or a checkpoint dict), found " +
                root.describe());
  }
  for (const char* key : {"model", "state_dict"}) {
    if (auto inner = root.get(key); inner && inner->kind == PyValue::Kind::kDict) return *inner;
  }
  return root;
}

std::string strip_module_prefix(const std::string& key) {
  return key.rfind("module.", 0) == 0 ? key.substr(7) : key;
}

ModelConfig read_config(const PyValue& cfg, const std::string& path) {
  ModelConfig config;
  if (auto v = cfg.get("variant"); v && v->kind == PyValue::Kind::kString) config.variant = v->s;
  if (auto v = cfg.get("maxdisp"); v && v->kind == PyValue::Kind::kInt) config.maxdisp = v->i;
  if (auto v = cfg.get("groups"); v && v->kind == PyValue::Kind::kInt) config.groups = v->i;
  if (auto v = cfg.get("ratio"); v && v->kind == PyValue::Kind::kFloat) config.ratio = v->f;
  try {
    config.validate();
  } catch (const Error& e) {
    throw Error(path + ": checkpoint config is invalid: " + e.what());
  }
  return config;
}

}  // namespace

StateDict module_state_dict(torch::nn::Module& module) {
  StateDict out;
  collect(module, "", out);
  return out;
}

std::string LoadReport::summary() const {
  std::ostringstream s;
  s << loaded.size() << " tensors loaded, " << unexpected.size() << " skipped (not in model), "
    << mismatched.size() << " skipped (shape), " << missing.size() << " missing (kept)";
  auto list = [&](const char* title, const std::vector<std::string>& keys) {
    if (keys.empty()) return;
    s << "\n  " << title << ":";
    for (const auto& k : keys) s << "\n    " << k;
  };
  list("skipped, not in the model", unexpected);
  list("skipped, shape differs (file vs model)", mismatched);
  list("missing from the file", missing);
  return s.str();
}

LoadReport load_state_dict(torch::nn::Module& module, const StateDict& source,
                           const LoadOptions& options, const std::string& origin) {
  StateDict target = module_state_dict(module);
  std::unordered_map<std::string, torch::Tensor> by_key;
  for (const auto& [key, tensor] : target) by_key.emplace(key, tensor);

  LoadReport report;
  std::unordered_map<std::string, bool> seen;
  std::vector<std::pair<torch::Tensor, torch::Tensor>> copies;
  for (const auto& [key, tensor] : source) {
    seen[key] = true;
    auto it = by_key.find(key);
    if (it == by_key.end()) {
      if (!options.partial) {
        throw Error(origin + ": key '" + key + "' " + shape_string(tensor) +
                    " is not in the model (use partial loading to skip it)");
      }
      report.unexpected.push_back(key);
      continue;
    }
    if (it->second.sizes() != tensor.sizes()) {
      const std::string what =
          key + ": " + shape_string(tensor) + " vs " + shape_string(it->second);
      if (!options.partial) {
        throw Error(origin + ": shape mismatch for '" + key + "': file has " +
                    shape_string(tensor) + ", model expects " + shape_string(it->second));
      }
      report.mismatched.push_back(what);
      continue;
    }
    // Values no network can run on are refused here, not found later as a NaN disparity.
    if (it->second.is_floating_point() && !tensor.is_floating_point()) {
      throw Error(origin + ": '" + key + "' holds " +
                  std::string(c10::toString(tensor.scalar_type())) +
                  " values where the model has floating-point ones");
    }
    if (tensor.is_floating_point() && tensor.numel() > 0 &&
        !torch::isfinite(tensor).all().item<bool>()) {
      throw Error(origin + ": '" + key + "' holds NaN or infinite values");
    }
    copies.emplace_back(it->second, tensor);
    report.loaded.push_back(key);
  }
  for (const auto& [key, tensor] : target) {
    if (!seen.count(key)) report.missing.push_back(key);
  }
  if (!options.partial && !report.missing.empty()) {
    throw Error(origin + ": " + std::to_string(report.missing.size()) +
                " model tensors are missing from the file, first '" + report.missing.front() +
                "' (use partial loading to keep them as they are)");
  }
  torch::NoGradGuard no_grad;
  for (auto& [dst, src] : copies) dst.copy_(src.to(dst.dtype()));
  return report;
}

StateDict read_tensor_dict(const PyValue& dict, const std::string& path) {
  StateDict state;
  for (const auto& [k, v] : dict.dict) {
    if (k->kind != PyValue::Kind::kString) continue;
    if (v->kind != PyValue::Kind::kTensor) {
      throw Error(path + ": entry '" + k->s + "' is a " + v->describe() + ", not a tensor");
    }
    state.emplace_back(strip_module_prefix(k->s), v->tensor);
  }
  if (state.empty()) throw Error(path + ": holds no tensors");
  return state;
}

WeightsFile read_weights(const std::string& path) {
  return read_weights(*read_torch_file(path), path);
}

WeightsFile read_weights(const PyValue& root, const std::string& path) {
  WeightsFile file;
  file.state = read_tensor_dict(find_tensor_dict(root, path), path);
  if (auto format = root.get("format"); format && format->s == kFormat) {
    // A later format may change what the entries mean: refuse it rather than misread it.
    auto version = root.get("version");
    if (!version || version->kind != PyValue::Kind::kInt) {
      throw Error(path + ": a tristereo checkpoint without an integer 'version'");
    }
    if (version->i < 1 || version->i > kFormatVersion) {
      throw Error(path + ": checkpoint format version " + std::to_string(version->i) +
                  "; this build reads version 1 to " + std::to_string(kFormatVersion) +
                  " (written by another tristereo?)");
    }
    if (auto cfg = root.get("config")) file.config = read_config(*cfg, path);
  }
  return file;
}

c10::Dict<std::string, torch::Tensor> tensor_dict(const StateDict& state, bool half) {
  c10::Dict<std::string, torch::Tensor> dict;
  for (const auto& [key, tensor] : state) {
    torch::Tensor t = tensor.detach().contiguous().cpu();
    // A tensor fp16 cannot hold (a batch norm's running variance after guided training reached
    // 214,000; fp16 ends at 65,504) stays float32 rather than become infinite.
    if (half && t.is_floating_point() &&
        (t.numel() == 0 || t.abs().max().item<double>() <= 65504.0)) {
      t = t.to(torch::kHalf);
    }
    dict.insert(key, t);
  }
  return dict;
}

c10::impl::GenericDict checkpoint_dict(TriStereoNetImpl& net, bool half) {
  const ModelConfig& c = net.config();
  c10::impl::GenericDict config(c10::StringType::get(), c10::AnyType::get());
  config.insert(std::string("variant"), c.variant);
  config.insert("maxdisp", c.maxdisp);
  config.insert("ratio", c.ratio);
  config.insert("groups", c.groups);
  c10::impl::GenericDict root(c10::StringType::get(), c10::AnyType::get());
  root.insert("format", std::string(kFormat));
  root.insert("version", kFormatVersion);
  root.insert("config", config);
  root.insert("model", tensor_dict(module_state_dict(net), half));
  return root;
}

void write_checkpoint(const std::string& path, TriStereoNetImpl& net, bool half) {
  write_torch_file(path, checkpoint_dict(net, half));
}

void write_state_dict(const std::string& path, const StateDict& state, bool half) {
  write_torch_file(path, tensor_dict(state, half));
}

TriStereoNet load_network(const std::string& path, const ModelConfig& fallback,
                          const LoadOptions& options, LoadReport* report) {
  WeightsFile file = read_weights(path);
  TriStereoNet net(file.config.value_or(fallback));
  LoadReport r = load_state_dict(*net, file.state, options, path);
  if (report) *report = std::move(r);
  // For inference until a trainer says otherwise: predict then switches nothing in it, so that
  // threads may share it.
  net->eval();
  return net;
}

}  // namespace tristereo
