// libFuzzer target for the request line of `infer --stdin` (what another process writes, one
// line a frame): any bytes give a request, a line to skip or an Error, never a crash; a request's
// id is one folder name and its paths are UTF-8 text without NUL.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "data/frame_requests.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  try {
    const std::optional<tristereo::FrameRequest> r =
        tristereo::parse_frame_request(line, "stdin", 1, 0);
    if (!r) return 0;
    if (r->id.empty() || r->id.find('/') != std::string::npos || r->id == "." || r->id == "..") {
      __builtin_trap();
    }
    for (const std::string* path : {&r->left, &r->middle, &r->right}) {
      if (path->find('\0') != std::string::npos) __builtin_trap();
    }
    if (r->left.empty() || r->right.empty()) __builtin_trap();
  } catch (const tristereo::Error&) {
  }
  return 0;
}
