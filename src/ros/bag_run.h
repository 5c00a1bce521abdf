#pragma once

// A recorded ROS 1 drive through a method, for `tristereo infer --bag`: the bag's sets as one
// stream (run/stream_run.h), the rig from a rig file, a calibration or the bag's camera_info;
// the outputs into a folder a set, or into a bag of the messages the node publishes, stamped as
// the views were.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "calib/calibration.h"
#include "core/rig.h"
#include "data/shard.h"
#include "infer/disparity_method.h"
#include "run/run_options.h"

namespace tristereo::ros_bridge {

struct BagRunOptions {
  std::string bag;
  std::vector<std::string> topics;  // Left, [Middle,] Right image topics
  double slop = 0.01;               // s: the largest spread of stamps fused into one set
  Shard shard;                      // the part of the drive run (data/shard.h)
  bool views_rectified = false;     // a rig file is given: raw views are not rectified
  // The rig file's (the second topic is Top where it is L-shaped); none: the bag's camera_info's.
  std::optional<RigLayout> layout;
};

// The method for the bag's rig (null where neither the caller nor the bag gives one).
using BagMethodFactory = std::function<std::unique_ptr<DisparityMethod>(const RigGeometry*)>;

// Whether run.out names a bag (ends in .bag) rather than a folder.
bool writes_bag(const RunOptions& run);

// Runs the drive: `rig` and `rectifier` from the caller's rig file or calibration where given;
// otherwise the bag's camera_info gives the rig and, for raw views (image_raw), their
// rectification. Throws Error naming the bag: raw and rectified topics mixed, raw views without
// camera_info, a bag to write without a rig.
void run_bag(const BagRunOptions& bag, const RunOptions& run, std::unique_ptr<RigGeometry> rig,
             const Rectifier* rectifier, const BagMethodFactory& make_method);

}  // namespace tristereo::ros_bridge
