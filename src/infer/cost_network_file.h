#pragma once

// The learned matching cost's file (classical/cost_network.h): JSON of format
// "tristereo-cost-network", version 1, kernel 3, input "standardised grey", its layers' weight
// (outputs x inputs * 9) and bias, and what scripts/train_matching_cost.py records of its
// training.

#include <memory>
#include <string>

#include "classical/cost_network.h"
#include "classical/tri_sgm.h"

namespace tristereo {

// The network in `text`; throws Error naming `path` and the field that is wrong.
CostNetwork parse_cost_network(const std::string& text, const std::string& path);
// The same from the file; throws Error naming it where it cannot be read.
std::shared_ptr<const CostNetwork> read_cost_network(const std::string& path);
// What --cost-model names: bundled (bundled_cost_network_path()) or a file.
std::shared_ptr<const CostNetwork> named_cost_network(const std::string& name);
// The command line's, Python's and the ROS node's default cost: the learned one (it beat census
// under cross-validation by scene, as triples and as pairs: docs/tri_sgm.md).
inline constexpr const char* kDefaultTriSgmCost = "learned";
// `o` with the network `model` names (bundled or a file: named_cost_network) where its learned
// cost has none; census options come back as they are. Called by MethodSettings::loaded, which
// make_disparity_method calls, and the Python module and the node where they are built, so that
// a bad `cost_model` is refused there.
TriSgmOptions with_cost_network(TriSgmOptions o, const std::string& model);

}  // namespace tristereo
