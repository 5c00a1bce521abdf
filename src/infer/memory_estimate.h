#pragma once

// A prediction's peak memory, known before it is spent: estimates from the image size and the
// disparity range, fitted to the peak resident memory of `tristereo infer` (fp32, 2 threads) at
// 320x240, 640x480 and 1280x960 and at maxdisp 128 and 256 (docs/speed.md, "Memory"), and what
// this process may use.

#include <cstdint>
#include <string>
#include <vector>

namespace tristereo {

// Bytes at the peak of one run of the network on `pixels` (H x W of the Left view) at `maxdisp`,
// the process's own libraries and weights included: the cost volumes and hourglass at a quarter
// of the resolution and the full-resolution regression grow with H x W x maxdisp.
double network_peak_bytes(double pixels, int64_t maxdisp);
// The same for tri-sgm (its matching cost and aggregation, D x H x W; with the learned cost,
// `learned_channels` features per pixel of each view beside them) and OpenCV's SGBM.
double tri_sgm_peak_bytes(double pixels, int64_t maxdisp, int learned_channels = 0);
double sgbm_peak_bytes(double pixels, int64_t maxdisp);
// The same for tri-sgm over any number of views (classical/multi_view.h): tri-sgm's, plus each
// view's whole-shift costs (a byte per pixel and shift, |share| maxdisp + 3 shifts) and, with the
// learned cost, its features twice (upright and in its matching frame). Not fitted to a
// measurement: the added terms are what the matcher allocates.
double multi_view_peak_bytes(double pixels, int64_t maxdisp, const std::vector<double>& shares,
                             int learned_channels = 0);

// What this process may hold: the lowest of the memory the system has available (MemAvailable,
// plus what this process holds already), its cgroup's limit and what an address-space limit
// (ulimit -v) leaves it; 0 where none can be read.
double available_memory_bytes();

// The budget a run keeps within: `max_memory_mb` where given (> 0), else available_memory_bytes().
double memory_budget_bytes(double max_memory_mb);

// Throws Error, before anything is allocated, where `estimate` exceeds `budget` (> 0): "`what`
// needs about N GB at its peak, more than the M GB this process may use; `remedy`".
void check_memory(double estimate, double budget, const std::string& what,
                  const std::string& remedy);

// This process's peak resident memory so far.
double peak_resident_bytes();

}  // namespace tristereo
