#pragma once

// Wall-clock seconds of a stage, as every timing the tool prints measures them.

#include <chrono>

namespace tristereo {

// Seconds from `start` until now, on the monotonic clock.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace tristereo
