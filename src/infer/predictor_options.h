#pragma once

// Every setting of the network's pipeline (PredictorSettings) that a user may give, bound once
// (setting_option.h): infer's and eval's options, the ROS node's parameters and the keywords of
// Python's Predictor come from this table. Not in it, and bound by each front end beside it:
// the weights, precision, range, threads and memory budget (shared with the classical methods
// or the loading), and the hints' source, which each front end extends with its own kind (infer
// a file, eval the ground truth, Python an array).

#include <string>
#include <vector>

#include "infer/predictor_settings.h"
#include "infer/setting_option.h"

namespace tristereo {

using PredictorOption = SettingOption<PredictorSettings>;

// In the order --help lists them.
const std::vector<PredictorOption>& predictor_options();
inline const PredictorOption& predictor_option(const std::string& name, const std::string& shown) {
  return find_setting(predictor_options(), name, shown);
}
inline std::vector<std::string> predictor_option_names() {
  return setting_names(predictor_options());
}

// What every front end starts from: infer's defaults (the hints from tri-sgm, the bundled veto
// for triples), the veto models not yet read (loaded() reads them).
PredictorSettings front_end_predictor_settings();

}  // namespace tristereo
