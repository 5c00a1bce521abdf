#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tristereo {

// The whole file, noted as one of the run's inputs (core/output_target.h); throws Error naming
// it when it cannot be opened or read.
std::vector<uint8_t> read_file_bytes(const std::string& path);

// A text file a user names (a rig description, a recipe, a list, `what` in errors): a regular
// file, or where `pipe_ok` also a FIFO or pipe (a list another process writes), of at most
// `max_bytes`; noted as one of the run's inputs. Throws Error naming it otherwise.
std::string read_text_file(const std::string& path, const std::string& what, size_t max_bytes,
                           bool pipe_ok = false);

// What a file of `mode` (stat's st_mode) is, in words: "a folder", "a FIFO", "a character
// device", ...
const char* file_type_name(unsigned mode);

// Throws Error where `path` is not a regular file (following links): "PATH: no such WHAT", or
// "PATH: a folder, not a WHAT"/"an WHAT" (a device, a FIFO, a socket likewise).
void require_regular_file(const std::string& path, const std::string& what);

// Where a file is written before it is renamed to `path`: "<path>.tmp<pid>" beside it.
std::string temporary_path(const std::string& path);

// Writes to temporary_path(path), then renames over `path`: a reader never sees a
// half-written file, and an interrupted write leaves the previous file intact. A link is
// written through; a target that is not a regular file, or is one of the run's inputs, is
// refused (core/output_target.h).
void write_file_atomically(const std::string& path, const void* data, size_t size);
inline void write_file_atomically(const std::string& path, const std::string& bytes) {
  write_file_atomically(path, bytes.data(), bytes.size());
}

// A folder of its own under the system's temporary one ("<tmp>/<prefix>XXXXXX"), removed with
// what it holds when this ends; throws Error where it cannot be created.
struct ScratchDir {
  std::string path;
  explicit ScratchDir(const std::string& prefix);
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir();
};

// The files a shell pattern ("calib/left_*.png") names, sorted; throws Error naming the pattern
// when none match.
std::vector<std::string> glob_files(const std::string& pattern);

}  // namespace tristereo
