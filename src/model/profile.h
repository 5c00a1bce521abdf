#pragma once

#include <string>
#include <vector>

#include "model/mac_counter.h"
#include "model/tristereo_net.h"

namespace tristereo {

// Parameter and multiply-accumulate figures of the inference graph, counted from the module tree
// and the tensor shapes of one real forward pass (batch 1).
struct NetworkProfile {
  struct Module {
    std::string name;
    int64_t params = 0;
    MacTally macs;
  };
  std::vector<Module> modules;                               // layers, in execution order
  std::vector<std::pair<std::string, MacTally>> operations;  // correlation, alignment, regression
  int64_t params = 0;
  MacTally layers;  // sum over modules: the profiler (thop) figure counts only these
  MacTally all;     // modules + operations
};

NetworkProfile profile_network(TriStereoNetImpl& net, int64_t height, int64_t width);

}  // namespace tristereo
