#include "infer/cost_network_file.h"

#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "infer/bundled_data.h"
#include "infer/json_matrix.h"

namespace tristereo {

namespace {

constexpr size_t kMaxLayers = 16;

void check_fields(const nlohmann::json& j, const std::string& path) {
  for (const auto& [key, value] : j.items()) {
    if (key != "format" && key != "version" && key != "kernel" && key != "input" &&
        key != "training" && key != "layers") {
      throw Error(path + ": unknown cost network field '" + key +
                  "' (known: format, version, kernel, input, training, layers)");
    }
  }
  // Compared as JSON values: a format that is not a string is not ours either (value() threw).
  if (!j.contains("format") || j["format"] != "tristereo-cost-network" || !j.contains("version") ||
      j["version"] != 1) {
    throw Error(path +
                ": not a cost network (expected format \"tristereo-cost-network\", version 1)");
  }
  if (!j.contains("kernel") || j["kernel"] != 3) throw Error(path + ": 'kernel' must be 3");
  if (!j.contains("input") || j["input"] != "standardised grey") {
    throw Error(path + ": 'input' must be \"standardised grey\"");
  }
}

}  // namespace

CostNetwork parse_cost_network(const std::string& text, const std::string& path) {
  const nlohmann::json j = parse_json_object(text, path, "a cost network");
  check_fields(j, path);
  const auto& layers = j.contains("layers") ? j["layers"] : nlohmann::json();
  if (!layers.is_array() || layers.empty() || layers.size() > kMaxLayers) {
    throw Error(path + ": 'layers' must be an array of 1 to " + std::to_string(kMaxLayers) +
                " layers");
  }
  CostNetwork network;
  for (size_t i = 0; i < layers.size(); ++i) {
    const std::string what = path + ": layer " + std::to_string(i);
    const auto& l = layers[i];
    if (!l.is_object() || !l.contains("weight") || !l.contains("bias") || l.size() != 2) {
      throw Error(what + ": expected an object of 'weight' and 'bias'");
    }
    network.layers.push_back({parse_json_matrix(l["weight"], true, what + " weight"),
                              parse_json_matrix(l["bias"], false, what + " bias")});
  }
  try {
    network.validate();
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  return network;
}

std::shared_ptr<const CostNetwork> read_cost_network(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file_bytes(path);
  return std::make_shared<const CostNetwork>(
      parse_cost_network(std::string(bytes.begin(), bytes.end()), path));
}

std::shared_ptr<const CostNetwork> named_cost_network(const std::string& name) {
  return read_cost_network(name == "bundled" ? bundled_cost_network_path() : name);
}

TriSgmOptions with_cost_network(TriSgmOptions o, const std::string& model) {
  if (o.cost == TriSgmCost::kLearned && !o.cost_network) o.cost_network = named_cost_network(model);
  return o;
}

}  // namespace tristereo
