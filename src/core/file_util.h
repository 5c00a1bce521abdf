#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tristereo {

// The whole file; throws Error naming it when it cannot be opened or read.
std::vector<uint8_t> read_file_bytes(const std::string& path);

// Writes to "<path>.tmp" beside it, then renames over `path`: a reader never sees a half-written
// file, and an interrupted write leaves the previous file intact.
void write_file_atomically(const std::string& path, const void* data, size_t size);
inline void write_file_atomically(const std::string& path, const std::string& bytes) {
  write_file_atomically(path, bytes.data(), bytes.size());
}

}  // namespace tristereo
