#include "core/threads.h"

#include <algorithm>
#include <atomic>
#include <thread>

#include "core/error.h"

namespace tristereo {

namespace {

std::atomic<int> g_threads{0};  // 0: not set

int all_cores() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

}  // namespace

void check_thread_count(int n, const std::string& what) {
  if (n < 1 || n > kMaxThreads) {
    throw Error(what + ": must be between 1 and " + std::to_string(kMaxThreads) + ", not " +
                std::to_string(n));
  }
}

void set_tool_threads(int n) { g_threads = n > 0 ? n : all_cores(); }

int tool_threads() {
  const int n = g_threads;
  return n > 0 ? n : all_cores();
}

}  // namespace tristereo
