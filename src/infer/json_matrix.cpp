#include "infer/json_matrix.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_text.h"

namespace tristereo {

namespace {

constexpr int kMaxWidth = 4096;
// A trained model's entries lie far below this; beyond it lie values float cannot hold.
constexpr double kMaxEntry = 1e6;

}  // namespace

cv::Mat parse_json_matrix(const nlohmann::json& j, bool rows, const std::string& what) {
  const auto fail = [&](const std::string& why) { throw Error(what + ": " + why); };
  if (!j.is_array() || j.empty() || j.size() > kMaxWidth) {
    fail("expected a non-empty array of at most " + std::to_string(kMaxWidth) + " entries");
  }
  const nlohmann::json wrapped = rows ? j : nlohmann::json::array({j});
  const size_t cols = wrapped[0].is_array() ? wrapped[0].size() : 0;
  if (cols == 0 || cols > kMaxWidth)
    fail("expected rows of 1 to " + std::to_string(kMaxWidth) + " numbers");
  cv::Mat m(static_cast<int>(wrapped.size()), static_cast<int>(cols), CV_32FC1);
  for (size_t r = 0; r < wrapped.size(); ++r) {
    if (!wrapped[r].is_array() || wrapped[r].size() != cols) {
      fail("row " + std::to_string(r) + " does not have " + std::to_string(cols) + " entries");
    }
    for (size_t c = 0; c < cols; ++c) {
      const auto& v = wrapped[r][c];
      if (!v.is_number() || !(std::abs(v.get<double>()) <= kMaxEntry)) {
        fail("entry [" + std::to_string(r) + "][" + std::to_string(c) +
             "] is not a number of magnitude at most 1e6");
      }
      m.at<float>(static_cast<int>(r), static_cast<int>(c)) = v.get<float>();
    }
  }
  return m;
}

nlohmann::json parse_json_object(const std::string& text, const std::string& path,
                                 const std::string& kind) {
  const nlohmann::json j = parse_json_text(text, path);
  if (!j.is_object()) throw Error(path + ": " + kind + " is a JSON object");
  return j;
}

}  // namespace tristereo
