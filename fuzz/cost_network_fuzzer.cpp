// libFuzzer target for the learned cost's network file (--cost-model reads any file a user
// names): any bytes give a network of at least one channel or an Error, never a crash or
// undefined behaviour.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "infer/cost_network_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const tristereo::CostNetwork network = tristereo::parse_cost_network(text, "fuzz.json");
    if (network.channels() < 1) __builtin_trap();
  } catch (const tristereo::Error&) {
  }
  return 0;
}
