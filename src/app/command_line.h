#pragma once

// What both executables do with a command line (the full tool, app/main.cpp, and the classical
// front end, app/front_main.cpp): the global options, the parse, the log, the tool's threads and
// a command's errors as one line.

#include <functional>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "app/commands.h"

namespace tristereo::app {

struct CommandLine {
  CLI::App app;
  GlobalOptions global;
  std::function<void()> run;  // set by the command chosen (add_*_command)
  // --threads and -v registered; one subcommand required.
  CommandLine();
};

// Parses argv; an exit status where the command line ends here (--help, a parse error, a
// misspelt command named with the commands there are), else nullopt with the log's pattern and
// level and set_tool_threads(--threads) set.
std::optional<int> parse_command_line(CommandLine& line, int argc, char** argv);

// Runs `run`: 0, or 1 with the error of what it threw as one log line.
int run_command(const std::function<void()>& run);

// Ends the process with `status` once the log and the standard streams are flushed, without the
// static destructors: LibTorch's deregister each of its operators, about 0.08 s of a single
// image's run. Every file a command writes is closed when the command returns.
[[noreturn]] void exit_now(int status);

}  // namespace tristereo::app
