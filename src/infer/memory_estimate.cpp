#include "infer/memory_estimate.h"

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace tristereo {

namespace {

constexpr double kMB = 1024.0 * 1024.0;

// A "Key: N kB" line of a /proc file, in bytes; 0 where unreadable.
double proc_kb_field(const char* path, const std::string& name) {
  std::ifstream in(path);
  std::string key;
  double kb = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    if (fields >> key && key == name && fields >> kb) return kb * 1024.0;
  }
  return 0;
}

// cgroup v2's memory.max (then v1's limit); 0 where there is none.
double cgroup_limit_bytes() {
  for (const char* path :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(path);
    std::string value;
    if (!(in >> value) || value == "max") continue;
    try {
      const double bytes = std::stod(value);
      if (bytes > 0 && bytes < 1e18) return bytes;  // v1 writes a huge number for "none"
    } catch (const std::exception&) {
    }
  }
  return 0;
}

}  // namespace

// Fitted to peak resident memory (fp32, 2 threads): measured 443, 1,053 and 3,225 MB
// at 320x240, 640x480 and 1280x960 (maxdisp 128) and 1,626 MB at 640x480, maxdisp 256.
double network_peak_bytes(double pixels, int64_t maxdisp) {
  return 300 * kMB + pixels * (600.0 + 14.6 * static_cast<double>(maxdisp));
}

// Measured 226, 383 and 1,010 MB at the same sizes (maxdisp 128), 572 MB at maxdisp 256.
double tri_sgm_peak_bytes(double pixels, int64_t maxdisp, int learned_channels) {
  // The learned cost's floats: three views' features and the two planes of a layer's input and
  // output while they are computed.
  return 175 * kMB + pixels * (70.0 + 4.8 * static_cast<double>(maxdisp) +
                               4.0 * 5 * static_cast<double>(learned_channels));
}

double multi_view_peak_bytes(double pixels, int64_t maxdisp, const std::vector<double>& shares,
                             int learned_channels) {
  double bytes = tri_sgm_peak_bytes(pixels, maxdisp, learned_channels);
  for (const double s : shares) {
    bytes += pixels * (std::abs(s) * static_cast<double>(maxdisp) + 3 +
                       4.0 * 2 * static_cast<double>(learned_channels));
  }
  return bytes;
}

// Measured 314 MB at 640x480, maxdisp 256.
double sgbm_peak_bytes(double pixels, int64_t maxdisp) {
  return 175 * kMB + pixels * (20.0 + 2.0 * static_cast<double>(maxdisp));
}

// What an address-space limit (ulimit -v) leaves this process: the addresses not yet taken, and
// what it holds already; 0 where there is no limit.
double address_space_left_bytes() {
  rlimit r{};
  if (getrlimit(RLIMIT_AS, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return 0;
  const double taken = proc_kb_field("/proc/self/status", "VmSize:");
  const double left = static_cast<double>(r.rlim_cur) - taken;
  return std::max(left, 0.0) + proc_kb_field("/proc/self/status", "VmRSS:");
}

double available_memory_bytes() {
  const double system = proc_kb_field("/proc/meminfo", "MemAvailable:");
  // What this process holds already (VmRSS) is its to use again.
  const double own = system > 0 ? system + proc_kb_field("/proc/self/status", "VmRSS:") : 0;
  double budget = 0;  // the lowest of the limits that are known
  for (const double limit : {own, cgroup_limit_bytes(), address_space_left_bytes()}) {
    if (limit > 0) budget = budget > 0 ? std::min(budget, limit) : limit;
  }
  return budget;
}

double memory_budget_bytes(double max_memory_mb) {
  return max_memory_mb > 0 ? max_memory_mb * kMB : available_memory_bytes();
}

void check_memory(double estimate, double budget, const std::string& what,
                  const std::string& remedy) {
  if (budget <= 0 || estimate <= budget) return;
  throw Error(fmt::format(
      "{} needs about {:.1f} GB at its peak, more than the {:.1f} GB this process may use "
      "(--max-memory, in Python max_memory_mb, or what the machine has free); {}",
      what, estimate / (1024 * kMB), budget / (1024 * kMB), remedy));
}

double peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;  // Linux counts in KB
}

}  // namespace tristereo
