#pragma once

// A stream's frames through one method, the weights loaded once: the next frame is read (and
// rectified) while this one is computed and the previous one written (core/pipeline.h), so memory
// stays flat and the outputs are those of the frames run one by one. infer's --list, --frames,
// --video, --stdin and --bag all run here.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "calib/calibration.h"
#include "core/rig.h"
#include "data/datasets.h"
#include "infer/disparity_method.h"
#include "run/run_options.h"
#include "run/sample_run.h"

namespace tristereo {

struct StreamStats {
  int64_t frames = 0, failed = 0;  // failed: requests answered with an error (--stdin)
  double seconds = 0, compute_seconds = 0, peak_memory_mb = 0;
};

// A frame as a stream's source gives it.
struct StreamFrame {
  Sample sample;      // its id set even where it could not be read
  int64_t line = 0;   // of a request stream: the request's line
  std::string error;  // of a request stream: why it could not be read (the stream goes on)
};
// The next frame, or none at the stream's end; called from the pipeline's reader alone.
using FrameSource = std::function<std::optional<StreamFrame>()>;

// The samples of `data`, in order (`data` outlives the source).
FrameSource dataset_source(const Dataset& data);

// Runs the stream: each frame into options.out/<id>. `write` takes each prediction in the
// stream's order (write_outputs where not given). `total` frames drive a progress bar (none where
// unknown, < 0). With `keep_going` a frame that fails carries its error to `write` and the stream
// goes on; otherwise the first error ends it. With options.seed_range each frame's search is
// seeded by the one before (StreamRangeSeed, the stream's own).
StreamStats run_stream(DisparityMethod& method, const FrameSource& source, int64_t total,
                       const Rectifier* rectifier, const RigGeometry* rig,
                       const RunOptions& options,
                       const std::function<void(const Prediction&)>& write = {},
                       bool keep_going = false);

// The stream's figures logged (frames, frame rate, seconds a frame, peak memory), and written as
// JSON into options.json where named.
void report_stream(const StreamStats& stats, const DisparityMethod& method,
                   const RunOptions& options);

// Runs `f`; where a frame's errors stay with it (keep_going), the message of what it throws goes
// into `error` instead.
template <class F>
void into_error(bool keep_going, std::string& error, F&& f) {
  if (!keep_going) return f();
  try {
    f();
  } catch (const std::exception& e) {
    error = e.what();
  }
}

}  // namespace tristereo
