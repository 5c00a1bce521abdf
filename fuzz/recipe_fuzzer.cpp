// libFuzzer target for the training-recipe parser (configs/*.json, written by hand): any bytes
// give a checked TrainConfig or an Error naming the file, never a crash, undefined behaviour or
// another exception type.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "train/train_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const tristereo::TrainConfig c =
        tristereo::parse_train_config(text, "fuzz.json", "/nonexistent");
    if (c.stages.empty() || c.rounds < 1) __builtin_trap();
  } catch (const tristereo::Error&) {
  }
  return 0;
}
