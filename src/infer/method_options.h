#pragma once

// Every setting of a classical method that a user may give, bound once: its name, what it takes,
// its help, and the one check of a value. The command line (--name-with-dashes), the ROS node
// (~name) and Python's Matcher (name=...) are bound from this table, so each takes the same
// settings with the same bounds and the same error text; what the table does not hold (the
// method, the range, the memory budget, threads) is shared with the network and bound by each
// front end beside it.

#include <string>
#include <vector>

#include "infer/disparity_method.h"
#include "infer/setting_option.h"

namespace tristereo {

// A row's per_run: eval chooses it for each variant and sample itself (views, fill, the SGBM
// pair): only infer, the node and Python take it.
using MethodOption = SettingOption<MethodSettings>;

// In the order --help lists them.
const std::vector<MethodOption>& method_options();
// The row `name` names; an Error "<shown>: unknown (the settings are ...)" otherwise.
inline const MethodOption& method_option(const std::string& name, const std::string& shown) {
  return find_setting(method_options(), name, shown);
}
// Every name, in order.
inline std::vector<std::string> method_option_names() { return setting_names(method_options()); }

// What every front end starts from: tri-sgm on its learned cost, holes filled (infer's defaults).
MethodSettings front_end_method_settings();

}  // namespace tristereo
