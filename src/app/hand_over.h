#pragma once

// The classical front end: the `tristereo` executable a user runs does not load LibTorch (half a
// second of start-up). It runs infer's classical methods itself and hands every other command
// line, as it is, to the full tool beside it (tristereo-full), which runs it from the start.

#include <string>

namespace tristereo::app {

// The command line this process was started with (main calls it first).
void keep_command_line(int argc, char** argv);

// Replaces this process with the full tool, on the same command line; `why` (what needs it) is
// logged with -v. Throws Error where the full tool cannot be run.
[[noreturn]] void hand_over_to_full_tool(const std::string& why);

}  // namespace tristereo::app
