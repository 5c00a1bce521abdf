#pragma once

// Other programs run without a shell: the arguments reach them as they are, so a path that holds
// quotes, `$(...)` or spaces is a path and never a command.

#include <sys/types.h>
#include <cstdio>
#include <optional>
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

// A program running beside this one, its standard input and output piped to this process and its
// standard error to /dev/null: the other end of a line protocol (`infer --stdin`).
class ChildProcess {
 public:
  // Starts argv[0] (searched on PATH) with argv[1..]; throws Error where it cannot start.
  explicit ChildProcess(const std::vector<std::string>& argv);
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();  // wait()

  // `line` and a newline to its standard input; throws Error where it has closed it.
  void write_line(const std::string& line);
  // Its next line of output without the newline; nullopt at the end of its output.
  std::optional<std::string> read_line();
  // Closes its standard input and output (what it has not read is dropped) and waits for it:
  // its exit status, -1 where it did not exit normally (the same on later calls).
  int wait();

 private:
  pid_t pid_ = -1;
  int input_ = -1;
  FILE* output_ = nullptr;
  int status_ = -1;
};

// Whether `name` is an executable file on PATH.
bool program_on_path(const std::string& name);

}  // namespace tristereo
