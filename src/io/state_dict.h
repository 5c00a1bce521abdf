#pragma once

// State dicts with PyTorch's key names, and the weights files that hold them (docs/design.md §7):
// our own checkpoints and files written by Python's torch.save.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "io/torch_file.h"
#include "model/tristereo_net.h"

namespace tristereo {

// Ordered (name, tensor) pairs; the order is PyTorch's state_dict order.
using StateDict = std::vector<std::pair<std::string, torch::Tensor>>;

// Parameters and buffers as PyTorch's Module.state_dict() lists them: per module in
// registration order, its own parameters, then its own buffers.
StateDict module_state_dict(torch::nn::Module& module);

struct LoadOptions {
  // Load what matches and report the rest, instead of refusing any mismatch.
  bool partial = false;
};

struct LoadReport {
  std::vector<std::string> loaded;
  std::vector<std::string> unexpected;  // in the file, not in the model (skipped)
  std::vector<std::string> missing;     // in the model, not in the file (left as they were)
  std::vector<std::string> mismatched;  // same key, different shape (skipped): "key: file vs model"

  bool complete() const { return unexpected.empty() && missing.empty() && mismatched.empty(); }
  // A few lines for the user: counts, and the keys that did not load.
  std::string summary() const;
};

// Copies `source` into `module`. Without options.partial, any unexpected, missing or
// mismatched key throws Error naming the key (and both shapes); `origin` names the file.
LoadReport load_state_dict(torch::nn::Module& module, const StateDict& source,
                           const LoadOptions& options = {}, const std::string& origin = "weights");

// What a weights file holds.
struct WeightsFile {
  StateDict state;
  std::optional<ModelConfig> config;  // present in our own checkpoints
};

// The tensors of a dict read from `path` (a "module." prefix removed); throws Error naming the
// file when an entry is not a tensor or there is none.
StateDict read_tensor_dict(const PyValue& dict, const std::string& path);

// Reads our checkpoints and Python torch.save files: a plain dict of tensors, or a dict holding
// one under "model" or "state_dict"; a "module." prefix (DataParallel) is removed.
WeightsFile read_weights(const std::string& path);
// The same from a file read already (`root`, read from `path`), for readers of more entries.
WeightsFile read_weights(const PyValue& root, const std::string& path);

// Our checkpoint: {"format": "tristereo", "version": 1, "config": {...}, "model": {state}}.
// half: floating tensors stored as float16 (half the size; loading converts back).
void write_checkpoint(const std::string& path, TriStereoNetImpl& net, bool half = false);
// That dict, for writers that add entries (training checkpoints).
c10::impl::GenericDict checkpoint_dict(TriStereoNetImpl& net, bool half = false);
// A state dict as the dict of tensors torch.save writes.
c10::Dict<std::string, torch::Tensor> tensor_dict(const StateDict& state, bool half = false);

// A plain dict of tensors, for Python's torch.load.
void write_state_dict(const std::string& path, const StateDict& state, bool half = false);

// Builds the network a weights file describes (its config, or `fallback` for plain PyTorch
// files) and loads the weights into it, in eval mode (inference: predict switches nothing).
TriStereoNet load_network(const std::string& path, const ModelConfig& fallback,
                          const LoadOptions& options = {}, LoadReport* report = nullptr);

}  // namespace tristereo
