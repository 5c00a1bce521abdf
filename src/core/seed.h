#pragma once

#include <cstdint>

namespace tristereo {

// Derives an independent 64-bit seed from a seed and an index (SplitMix64 finaliser), so that
// every sample, row or epoch gets its own random stream, reproducible from the seed alone.
inline uint64_t mix_seed(uint64_t seed, uint64_t index) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ull + index + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace tristereo
