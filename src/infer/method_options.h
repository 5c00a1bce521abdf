#pragma once

// Every setting of a classical method that a user may give, bound once: its name, what it takes,
// its help, and the one check of a value. The command line (--name-with-dashes), the ROS node
// (~name) and Python's Matcher (name=...) are bound from this table, so each takes the same
// settings with the same bounds and the same error text; what the table does not hold (the
// method, the range, the memory budget, threads) is shared with the network and bound by each
// front end beside it.

#include <functional>
#include <string>
#include <vector>

#include "infer/disparity_method.h"

namespace tristereo {

enum class OptionType { kSwitch, kInteger, kReal, kName, kFile };

struct MethodOption {
  std::string name;  // snake_case: ~name, name=; --name-with-dashes (a switch: --no-name too)
  OptionType type;
  std::string takes;  // what a value may be, for help and errors: "between 0 and 16"
  std::string help;
  // eval chooses it for each variant and sample itself (views, fill, the SGBM pair): only infer,
  // the node and Python take it.
  bool per_run = false;
  // Sets the value `text` writes, checked; an Error "<shown>: must be <takes>, not <text>"
  // otherwise (<shown>: the front end's name of the option, e.g. "--census-weight").
  std::function<void(MethodSettings&, const std::string& text, const std::string& shown)> set;
  std::function<std::string(const MethodSettings&)> text;  // the value as set would read it
};

// In the order --help lists them.
const std::vector<MethodOption>& method_options();
// The row `name` names; an Error "<shown>: unknown (the settings are ...)" otherwise.
const MethodOption& method_option(const std::string& name, const std::string& shown);
// Every name, in order.
std::vector<std::string> method_option_names();
// "--census-weight" for "census_weight".
std::string command_line_flag(const MethodOption& option);
// The text of a switch's value: "true" or "false"; set takes those, "1" and "0".
inline const char* switch_text(bool on) { return on ? "true" : "false"; }

// What every front end starts from: tri-sgm on its learned cost, holes filled (infer's defaults).
MethodSettings front_end_method_settings();

}  // namespace tristereo
