#pragma once

#include <string>

namespace tristereo {

// What a run may write: a file the tool writes never replaces what is not its own to replace.
// Readers note each input they open; every writer asks for its target first.

// A run of the tool: while one lives, the files readers open are its inputs (a library's
// caller, as Python's, has no run: what it reads and writes is its own business). The inputs
// are forgotten when the last run ends.
class InputScope {
 public:
  InputScope();
  ~InputScope();
  InputScope(const InputScope&) = delete;
  InputScope& operator=(const InputScope&) = delete;
};

// Within a run, notes `path` as one of its inputs (by device and inode, so links and other
// names of it count); a path that does not exist is ignored. Thread-safe. The first 1024 inputs
// (a run's calibration, weights, recording) are kept for the run; later ones (a stream's frames)
// for the last 65536, so a server's memory stays flat.
void note_input(const std::string& path);

// `path` is no longer one of the run's inputs: a file the run read and goes on to replace as its
// own (the checkpoint a training run resumes from, which it writes again).
void release_input(const std::string& path);

// The file a write to `path` replaces: `path` with its links resolved (a link is written
// through, not replaced). Throws Error naming `path` where that exists and is not a regular file
// (a folder, a device, a FIFO, a socket) or is one of the run's inputs.
std::string output_target(const std::string& path);

// Whether `path` names a regular file that is not one of the run's inputs: an earlier output
// that may be removed.
bool removable_output(const std::string& path);

}  // namespace tristereo
