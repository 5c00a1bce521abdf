// libFuzzer target for the list-file parser (every dataset reader's entry point): any bytes give
// entries or an Error naming the file and line, never a crash.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "data/list_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto entries = tristereo::parse_list(text, "fuzz.txt", 1, 4, "fields");
    for (const auto& e : entries) {
      if (e.fields.empty() || e.fields.size() > 4 || e.line < 1) __builtin_trap();
    }
  } catch (const tristereo::Error&) {
  }
  return 0;
}
