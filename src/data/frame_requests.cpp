#include "data/frame_requests.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace tristereo {

namespace {

std::vector<std::string> split_paths(const std::string& line) {
  std::vector<std::string> fields;
  if (line.find('\t') != std::string::npos) {
    std::stringstream in(line);
    for (std::string f; std::getline(in, f, '\t');) {
      if (!f.empty()) fields.push_back(f);
    }
  } else {
    std::stringstream in(line);
    for (std::string f; in >> f;) fields.push_back(f);
  }
  return fields;
}

// The JSON form's fields; `where` names the line.
FrameRequest from_json(const std::string& line, const std::string& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not a JSON object (" + e.what() + ")");
  }
  if (!j.is_object()) throw Error(where + ": not a JSON object");
  FrameRequest r;
  for (const auto& [key, value] : j.items()) {
    std::string* field = key == "left"     ? &r.left
                         : key == "middle" ? &r.middle
                         : key == "right"  ? &r.right
                         : key == "id"     ? &r.id
                                           : nullptr;
    if (!field) {
      throw Error(
          fmt::format("{}: unknown key \"{}\" (known: left, middle, right, id)", where, key));
    }
    if (!value.is_string() || value.get<std::string>().empty()) {
      throw Error(fmt::format("{}: \"{}\" must be a non-empty string", where, key));
    }
    *field = value.get<std::string>();
  }
  if (r.left.empty() || r.right.empty()) throw Error(where + ": needs \"left\" and \"right\"");
  return r;
}

void check_id(const std::string& id, const std::string& where) {
  if (id == "." || id == ".." || id.size() > 255 || id.find('/') != std::string::npos ||
      id.find('\0') != std::string::npos) {
    throw Error(
        fmt::format("{}: id \"{}\" is not one folder name (no '/', not . or .., at most "
                    "255 bytes)",
                    where, id));
  }
}

}  // namespace

std::optional<FrameRequest> parse_frame_request(const std::string& line, const std::string& source,
                                                int64_t number, int64_t index) {
  const size_t first = line.find_first_not_of(" \t\r");
  if (first == std::string::npos || line[first] == '#') return std::nullopt;
  std::string text = line.substr(first);
  while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t')) {
    text.pop_back();
  }
  const std::string where = fmt::format("{}:{}", source, number);
  FrameRequest r;
  if (text[0] == '{') {
    r = from_json(text, where);
  } else {
    const std::vector<std::string> paths = split_paths(text);
    if (paths.size() != 2 && paths.size() != 3) {
      throw Error(fmt::format(
          "{}: {} path(s); expected LEFT [MIDDLE] RIGHT (tab-separated where a path holds a "
          "space) or a JSON object",
          where, paths.size()));
    }
    r.left = paths.front();
    r.right = paths.back();
    if (paths.size() == 3) r.middle = paths[1];
  }
  if (r.id.empty()) r.id = fmt::format("{:06d}", index);
  check_id(r.id, where);
  return r;
}

}  // namespace tristereo
