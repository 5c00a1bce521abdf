#pragma once

// A model file's matrix in JSON (the veto's and the learned cost's layers).

#include <string>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

namespace tristereo {

// A weight (`rows`: an array of rows of equal length, at most 4096 by 4096) or a bias (one row)
// as CV_32FC1; every entry a number of magnitude at most 1e6. Throws Error naming `what`.
cv::Mat parse_json_matrix(const nlohmann::json& j, bool rows, const std::string& what);

}  // namespace tristereo
