#pragma once

// What a user waits for (`bench --processes`): each method's whole process for one image against
// the same process fed a stream of frames, and a request's round trip to `infer --stdin`.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/disparity_range.h"

namespace tristereo::app {

struct ProcessBenchOptions {
  std::vector<std::string> methods;  // net, tri-sgm, sgbm
  int runs = 3;                      // single-image processes per case (their median)
  int frames = 8;                    // of each stream and of the requests
  int maxdisp = kDefaultMaxdisp;     // every method searches [0, maxdisp)
  int threads = 1;                   // --threads of the processes
};

// For a KITTI-size stereo pair (the bundled KITTI 2015 000000, 1242x375) and a 640x480 triple
// (the bundled Art, resized) and each method, `tristereo infer` (the front end beside this
// executable, app/hand_over.h): the median wall
// time of one image as its own process (loading, first-call set-up, the work, writing); the
// frame rate, compute time per frame and peak memory of `infer --frames` over `frames` copies;
// and the median round trip of a request to `infer --stdin` after its first. Prints a table;
// returns one JSON object per input and method. Throws Error naming the command that failed.
nlohmann::ordered_json bench_processes(const ProcessBenchOptions& options);

}  // namespace tristereo::app
