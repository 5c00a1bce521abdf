#pragma once

// What `tristereo infer` (and the demo, which runs it on the bundled samples) is told, and the
// steps between the command line and the runs of run/: the rig, the method, the checks of what
// goes together. Compiled into both executables (app/hand_over.h).

#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "calib/calibration.h"
#include "core/rig.h"
#include "data/datasets.h"
#include "data/disparity_io.h"
#include "infer/cost_network_file.h"
#include "infer/disparity_method.h"
#include "infer/method_options.h"
#include "infer/predictor_settings.h"
#include "run/run_options.h"
#include "run/sample_run.h"

namespace tristereo::app {

struct InferOptions {
  NetworkOptions network;
  // --method and the classical methods' settings (infer/method_options.h); the range and the
  // memory budget are set from --maxdisp and --max-memory by make_method.
  MethodSettings method = front_end_method_settings();
  std::string left, middle, right;
  std::string top;                     // an L-shaped rig's Top view, in Middle's place
  std::vector<std::string> rig_views;  // --view: a rig of K views' images, in the rig's order
  std::string list, root, dataset = "carla";
  std::string frames;              // a rig's recorded frames: frames/left, [middle,] right
  std::vector<std::string> video;  // or its videos: Left, [Middle,] Right
  std::string bag;  // a recorded ROS drive, its image `topics` matched by stamp within `slop`
  std::vector<std::string> topics;
  double slop = 0.01;
  bool stdin_requests = false;  // frames requested on standard input, answered on its output
  std::string shard;            // --shard K/N: a stream's K-th of N parts (data/shard.h)
  std::string rig_path, calib_path, precision = "auto";
  std::string gt;
  double gt_scale = 0;  // 0: by file type (PFM, KITTI PNG)
  // --out, the outputs, --min-confidence, --seed-range, --json, -v (its rig name and ratio are
  // set from the rig options by run_options).
  RunOptions run;
  PredictorSettings predictor;        // the network's (hint source from `hints`)
  std::string hints = kDefaultHints;  // tri-sgm | none | a file
  bool hints_given = false;           // on the command line (a classical method refuses them)
};

// The file the rig comes from: --rig's or --calib's ("" where neither is given).
inline const std::string& rig_file(const InferOptions& o) {
  return o.rig_path.empty() ? o.calib_path : o.rig_path;
}

// The runs' options: `o.run` with the rig's file (rig_file) and --ratio's ratio.
RunOptions run_options(const InferOptions& o);

// The network a run uses (--weights or the bundled ones), or the classical matcher --method
// names over [0, --maxdisp); in the classical front end the network hands the command line over.
std::unique_ptr<DisparityMethod> make_method(const InferOptions& o);

// With the network's metrics (LibTorch): the sample's EPE, D1, px-1, MRE and px-re-1 against
// `gt` printed, an Error where no pixel can be scored; the front end hands over.
void report_metrics(const cv::Mat& disparity, const DisparityMap& gt, double maxdisp,
                    const std::string& name, const std::string& gt_name);

#ifdef TRISTEREO_CLASSICAL_FRONT
// What the classical front end cannot run ("" where it can): the reason to hand over.
std::string needs_full_tool(const InferOptions& o);
#endif

// --rig or --calib (not both): the rig's geometry, and the calibration's rectifier; with every
// output turned off there is nothing to write, an error.
void read_geometry(const InferOptions& o, std::unique_ptr<RigGeometry>& rig,
                   std::unique_ptr<Rectifier>& rectifier);

// --top and --view with the rig: what runs one sample, against what the rig is. --ratio, where
// named, must be the rig's.
void check_layout(const InferOptions& o, const RigGeometry* rig);
void check_ratio(const InferOptions& o, const RigGeometry* rig);
// --hints and --weights are the network's: a classical method refuses them.
void check_method_options(const InferOptions& o);

// `p` written (run/sample_run.h) after it is scored against `gt` where given (named `gt_name`):
// a ground truth with nothing to score is an error before any file.
void write_scored(const Prediction& p, const DisparityMethod& method, const RigGeometry* rig,
                  const RunOptions& run, const DisparityMap* gt, const std::string& gt_name);

// One sample from --left, --middle/--top, --right or --view (with --gt and --hints FILE),
// rectified where a calibration is given, into --out.
void run_one_sample(const InferOptions& o, DisparityMethod& method, const RigGeometry* rig,
                    const Rectifier* rectifier, bool hint_file);

// The samples of --list, --frames or --video (a video per camera: the second is Top where
// `layout`, the rig file's, is L-shaped).
std::unique_ptr<Dataset> open_stream(const InferOptions& o, RigLayout layout);

}  // namespace tristereo::app
