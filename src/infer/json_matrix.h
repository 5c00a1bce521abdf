#pragma once

// A model file in JSON (the veto's and the learned cost's): the object, and its layers' matrices.

#include <string>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

namespace tristereo {

// A weight (`rows`: an array of rows of equal length, at most 4096 by 4096) or a bias (one row)
// as CV_32FC1; every entry a number of magnitude at most 1e6. Throws Error naming `what`.
cv::Mat parse_json_matrix(const nlohmann::json& j, bool rows, const std::string& what);

// The JSON object in `text`, read from `path`; throws Error naming `path` where it is not JSON or
// not an object (`kind`: "a veto model", in "PATH: a veto model is a JSON object").
nlohmann::json parse_json_object(const std::string& text, const std::string& path,
                                 const std::string& kind);

}  // namespace tristereo
