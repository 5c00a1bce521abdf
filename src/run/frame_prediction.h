#pragma once

// One frame through a method, as every front end runs it (infer, its streams, the ROS node, the
// bag runner): the rig checked against the views and carried by the sample, a stream's search
// seeded, the confidence cut applied.

#include <string>

#include <opencv2/core.hpp>

#include "core/rig.h"
#include "data/sample.h"
#include "infer/disparity_method.h"
#include "infer/predict_times.h"

namespace tristereo {

struct FramePrediction {
  cv::Mat disparity, confidence;  // confidence empty where the method has none
  PredictTimes times;
};

// `method` on `sample` at the rig's ratio (`rig` checked to fit its views, named `rig_name` in
// the error; without a rig, `ratio`: 0 for the method's own); a stream's `seed` limits the
// search and takes the disparity; pixels below `min_confidence` become 0 (an Error where the
// method gives no confidence).
FramePrediction predict_frame(DisparityMethod& method, Sample& sample, const RigGeometry* rig,
                              const std::string& rig_name, double ratio, double min_confidence,
                              StreamRangeSeed* seed = nullptr);

}  // namespace tristereo
