#pragma once

// infer --stdin: frames requested a line at a time by another process (a robot's), each
// answered by one JSON line once its files are written, the weights loaded once.

#include <iostream>
#include <string>

#include "calib/calibration.h"
#include "core/rig.h"
#include "infer/disparity_method.h"
#include "run/run_options.h"
#include "run/stream_run.h"

namespace tristereo {

// The frames requested on `in` (data/frame_requests.h, named `name` in errors), each read as its
// line arrives; a line that cannot be parsed or read, is too long or repeats an id becomes a
// frame with its error.
FrameSource request_source(std::istream& in, const std::string& name);

// The requests on `in` served until it ends, replies on `out`, in the requests' order:
// {"line", "id", "out", "files", "seconds"} or {"line", "id", "error"}. A request that fails is
// answered with its error and the rest are served; the run then ends in an Error counting them.
// `out` carries the replies alone: the log must go elsewhere (standard error).
void serve_requests(DisparityMethod& method, std::istream& in, std::ostream& out,
                    const Rectifier* rectifier, const RigGeometry* rig, const RunOptions& options);

}  // namespace tristereo
