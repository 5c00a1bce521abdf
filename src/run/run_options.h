#pragma once

// What a run of a method over samples does with each one besides the method: where and what it
// writes, the confidence cut, a stream's range seeding and report. The command line's infer, the
// demo and the bag runner fill it; the runs here read it and keep no state of their own.

#include <string>

#include "infer/outputs.h"

namespace tristereo {

struct RunOptions {
  std::string out;  // the outputs' folder; a stream's holds one folder a frame
  OutputOptions outputs;
  double min_confidence = 0;  // pixels less confident are written as 0 (unknown)
  bool seed_range = false;    // a stream's classical searches seeded by the previous frame
  std::string json;           // a stream's frames, frame rate and memory written here
  bool verbose = false;       // each frame's stage times logged
  std::string rig_name;       // the rig's file, for messages ("the rig" where empty)
  double ratio = 0;           // the samples' rig ratio where no rig is given (0: the method's)
};

}  // namespace tristereo
