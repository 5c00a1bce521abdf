#pragma once

// Other programs run without a shell: the arguments reach them as they are, so a path that holds
// quotes, `$(...)` or spaces is a path and never a command.

#include <string>
#include <vector>

namespace tristereo {

struct ProcessOptions {
  std::string output;       // file for the program's stdout and stderr; empty: /dev/null
  std::string working_dir;  // empty: this process's
};

// Runs argv[0] (searched on PATH when it has no '/') with argv[1..]; returns its exit status,
// or -1 where it could not start or did not exit normally.
int run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {});

// The same, stdout read into `out` (stderr to /dev/null).
int run_process_capture(const std::vector<std::string>& argv, std::string& out);

// Whether `name` is an executable file on PATH.
bool program_on_path(const std::string& name);

}  // namespace tristereo
