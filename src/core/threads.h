#pragma once

// How many threads the tool's own parallel work (tri-sgm, the classical methods) uses: --threads,
// set once where a process starts (the command line's main, the Python module's calls, the ROS
// node); LibTorch's own count is set beside it where LibTorch is loaded.

#include <string>

namespace tristereo {

// More threads than this is a typing error: each one slows the next on any CPU sold today.
inline constexpr int kMaxThreads = 256;

// Throws Error naming `what` where n is not in [1, kMaxThreads].
void check_thread_count(int n, const std::string& what);

// n >= 1; 0 or less: all cores.
void set_tool_threads(int n);
// What set_tool_threads set, else all cores (at least 1).
int tool_threads();

}  // namespace tristereo
