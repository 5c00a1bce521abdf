// libFuzzer target for the rig description parser (rig.json, which users write by hand): any
// bytes give a valid rig or an Error, never a crash or undefined behaviour.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/rig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const tristereo::RigGeometry rig = tristereo::parse_rig(text, "fuzz.json");
    if (!(rig.ratio() >= 1) || !std::isfinite(rig.depth(1.0))) __builtin_trap();
  } catch (const tristereo::Error&) {
  }
  return 0;
}
