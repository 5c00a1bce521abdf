#pragma once

#include <string>

#include "model/mac_counter.h"
#include "model/stage_timer.h"

namespace tristereo {

// Names the stage of the network ("feature_extraction", "cost_volume", "ga.narrow", ...) whose
// work runs inside it: its multiply-accumulates go to the active MacCounter under that name and
// its wall time to the active StageTimer.
class StageScope {
 public:
  explicit StageScope(const std::string& name) : time_(name), macs_(name) {}

 private:
  TimedScope time_;  // first in, last out: the time includes the counting
  MacScope macs_;
};

}  // namespace tristereo
