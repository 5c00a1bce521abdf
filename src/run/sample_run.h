#pragma once

// One sample of infer's runs: predicted (run/frame_prediction.h), then written into its folder
// with the outputs RunOptions asks for; a calibration's views rectified first.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/calibration.h"
#include "core/rig.h"
#include "data/disparity_io.h"
#include "data/sample.h"
#include "infer/disparity_method.h"
#include "infer/predict_times.h"
#include "run/run_options.h"

namespace tristereo {

// One sample's prediction, before it is written.
struct Prediction {
  Sample sample;
  std::string dir;  // where its outputs go
  cv::Mat disparity, confidence;
  PredictTimes times;
  double seconds = 0;  // its computation's
  int64_t line = 0;    // of a request stream (--stdin): the request's line
  std::string error;   // of a request stream: why this frame has no outputs
};

// A sample's views are of the rig's layout: a Top view where the rig is L-shaped, none where it
// is in line (a stereo pair, the L-R pair of either, runs on both). An Error naming both.
void check_sample_layout(const Sample& sample, const RigGeometry* rig, const std::string& rig_name);

// The method on `sample` at the rig's ratio (else options.ratio, else the method's own); a
// stream's `seed` (--seed-range) limits its search and takes its disparity.
Prediction predict_sample(DisparityMethod& method, Sample sample, std::string dir,
                          const RigGeometry* rig, const RunOptions& options,
                          StreamRangeSeed* seed = nullptr);

// Its files, returned; with a ground truth its error map (error.png) too (scored before, where
// the metrics are: they need LibTorch); the stage times where options.verbose. Outputs an
// earlier run left in the folder that this one does not write are removed.
std::vector<std::string> write_outputs(const Prediction& p, const DisparityMethod& method,
                                       const RigGeometry* rig, const RunOptions& options,
                                       const DisparityMap* gt = nullptr);

// The sample in the calibration's rectified frame (unchanged without one), where the outputs
// are written.
Sample rectified(const Rectifier* rectifier, Sample s);

}  // namespace tristereo
