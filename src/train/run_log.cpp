#include "train/run_log.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"

namespace tristereo {
namespace {

// The step a log line records, if any.
std::optional<int64_t> line_step(const std::string& line) {
  if (line.empty()) return std::nullopt;
  if (line[0] == '{') {
    const auto j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("step") && j["step"].is_number_integer()) {
      return j["step"].get<int64_t>();
    }
    return std::nullopt;
  }
  try {
    size_t used = 0;
    const int64_t step = std::stoll(line, &used);
    if (used < line.size() && line[used] == '\t') return step;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

}  // namespace

void truncate_log_after(const std::string& path, int64_t step) {
  if (!std::filesystem::exists(path)) return;
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the run's log to resume it");
  std::string kept, line;
  bool dropped = false;
  while (std::getline(in, line)) {
    const std::optional<int64_t> s = line_step(line);
    if (s && *s > step) {
      dropped = true;
      continue;
    }
    kept += line + "\n";
  }
  if (dropped) write_file_atomically(path, kept);
}

}  // namespace tristereo
