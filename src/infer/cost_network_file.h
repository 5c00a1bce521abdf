#pragma once

// The learned matching cost's file (classical/cost_network.h): JSON of format
// "tristereo-cost-network", version 1, kernel 3, input "standardised grey", its layers' weight
// (outputs x inputs * 9) and bias, and what scripts/train_matching_cost.py records of its
// training.

#include <memory>
#include <string>

#include "classical/cost_network.h"

namespace tristereo {

// The network in `text`; throws Error naming `path` and the field that is wrong.
CostNetwork parse_cost_network(const std::string& text, const std::string& path);
// The same from the file; throws Error naming it where it cannot be read.
std::shared_ptr<const CostNetwork> read_cost_network(const std::string& path);
// What --cost-model names: bundled (bundled_cost_network_path()) or a file.
std::shared_ptr<const CostNetwork> named_cost_network(const std::string& name);

}  // namespace tristereo
