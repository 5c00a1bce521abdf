#pragma once

// Reading and writing the files of Python's `torch.save` (the zip format, PyTorch >= 1.6).
// LibTorch's own `pickle_load` turns the `collections.OrderedDict` that
// `torch.save(model.state_dict())` writes into None, so the pickle is read by our own small
// interpreter, which understands the opcodes and globals torch.save uses.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

namespace tristereo {

// A value of the unpickled object tree.
struct PyValue {
  enum class Kind {
    kNone,
    kBool,
    kInt,
    kFloat,
    kString,
    kBytes,
    kTensor,
    kList,
    kTuple,
    kDict,
    kGlobal,
    kObject
  };
  Kind kind = Kind::kNone;
  bool b = false;
  int64_t i = 0;
  double f = 0.0;
  std::string s;  // string, bytes, or the "module.name" of a global / object's class
  torch::Tensor tensor;
  std::vector<std::shared_ptr<PyValue>> items;  // list, tuple, object arguments
  std::vector<std::pair<std::shared_ptr<PyValue>, std::shared_ptr<PyValue>>> dict;

  // Dict lookup by string key; nullptr when absent or not a dict.
  std::shared_ptr<PyValue> get(const std::string& key) const;
  std::string describe() const;  // "dict", "tensor", "object argparse.Namespace", ...
};

using PyValuePtr = std::shared_ptr<PyValue>;

// Reads a torch.save file; throws Error naming the file and what was wrong.
PyValuePtr read_torch_file(const std::string& path);

// A torch.save file's pickle (its data.pkl), the tensor storages read by `records` ("data/0" ->
// bytes; false when absent): read_torch_file's interpreter on bytes, for tests and fuzzing.
// Throws Error naming `name` and what was wrong.
using TorchRecordReader =
    std::function<bool(const std::string& record, std::vector<uint8_t>& bytes)>;
PyValuePtr unpickle_torch_file(const char* data, size_t size, const TorchRecordReader& records,
                               const std::string& name);

// Writes `value` with torch::pickle_save (loadable by Python's torch.load), atomically: to a
// temporary file beside `path`, then renamed over it.
void write_torch_file(const std::string& path, const torch::IValue& value);

}  // namespace tristereo
