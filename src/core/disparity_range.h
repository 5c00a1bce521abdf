#pragma once

// The disparity range every method searches unless told otherwise, on the wide (L-R) scale:
// [0, kDefaultMaxdisp). It is the bundled weights' own range (a test reads it from the weights
// file), so that the network, tri-sgm and SGBM run by `infer`, the node and the Python module
// search the same disparities by default. (A new network's architecture default is the paper's
// 192, ModelConfig::maxdisp; weights of any range run at any other.)

namespace tristereo {

inline constexpr int kDefaultMaxdisp = 128;

}  // namespace tristereo
