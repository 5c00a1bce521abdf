// libFuzzer target for the torch.save pickle interpreter (read_torch_file reads what users hand
// in as --weights): any bytes as a file's data.pkl give a value tree or an Error, never a crash
// or undefined behaviour. Every tensor record holds 256 zero bytes.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/torch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const tristereo::TorchRecordReader records = [](const std::string& record,
                                                  std::vector<uint8_t>& bytes) {
    bytes.assign(256, 0);
    return record.rfind("data/", 0) == 0;
  };
  try {
    const tristereo::PyValuePtr v = tristereo::unpickle_torch_file(
        reinterpret_cast<const char*>(data), size, records, "fuzz.pt");
    if (!v) __builtin_trap();
    (void)v->describe();
  } catch (const tristereo::Error&) {
  }
  return 0;
}
