#include "data/frame_requests.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/json_text.h"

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
  const nlohmann::json j = parse_json_text(line, where);
  if (!j.is_object()) throw Error(where + ": not a JSON object");
  FrameRequest r;
  for (const auto& [key, value] : j.items()) {
    std::string* field = key == "left"     ? &r.left
                         : key == "middle" ? &r.middle
                         : key == "right"  ? &r.right
                         : key == "top"    ? &r.top
                         : key == "id"     ? &r.id
                                           : nullptr;
    if (!field) {
      throw Error(
          fmt::format("{}: unknown key \"{}\" (known: left, middle, top, right, id)", where, key));
    }
    if (!value.is_string() || value.get<std::string>().empty()) {
      throw Error(fmt::format("{}: \"{}\" must be a non-empty string", where, key));
    }
    *field = value.get<std::string>();
    if (field->find('\0') != std::string::npos) {  // written as \u0000: a path cut short
      throw Error(
          fmt::format("{}: \"{}\" holds a NUL (\\u0000; a path cannot hold one)", where, key));
    }
  }
  if (r.left.empty() || r.right.empty()) throw Error(where + ": needs \"left\" and \"right\"");
  if (!r.middle.empty() && !r.top.empty()) {
    throw Error(where +
                ": \"middle\" is an in-line rig's view, \"top\" an L-shaped rig's: give one");
  }
  return r;
}

// The column (from 1) of the first byte that does not continue valid UTF-8, or 0 where all do.
size_t invalid_utf8_column(const std::string& text) {
  size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    size_t more = 0;
    unsigned lowest = 0;  // the smallest code point of that length: longer forms are invalid
    if (c < 0x80) {
      more = 0;
    } else if (c >= 0xC2 && c <= 0xDF) {
      more = 1, lowest = 0x80;
    } else if (c >= 0xE0 && c <= 0xEF) {
      more = 2, lowest = 0x800;
    } else if (c >= 0xF0 && c <= 0xF4) {
      more = 3, lowest = 0x10000;
    } else {
      return i + 1;
    }
    if (i + more >= text.size()) return i + 1;  // cut short
    unsigned code = more == 0 ? c : c & (0x3F >> more);
    for (size_t k = 1; k <= more; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next & 0xC0) != 0x80) return i + 1;
      code = (code << 6) | (next & 0x3F);
    }
    if (code < lowest || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return i + 1;
    i += more + 1;
  }
  return 0;
}

// A request is UTF-8 text without NUL: a path cut at a NUL would name another file, and a reply
// must be able to quote it.
void check_text(const std::string& line, const std::string& where) {
  if (const size_t nul = line.find('\0'); nul != std::string::npos) {
    throw Error(
        fmt::format("{}: a NUL byte at column {} (a path cannot hold one)", where, nul + 1));
  }
  if (const size_t column = invalid_utf8_column(line); column > 0) {
    throw Error(fmt::format("{}: byte 0x{:02X} at column {} is not UTF-8 (requests are UTF-8 text)",
                            where, static_cast<unsigned char>(line[column - 1]), column));
  }
}

void check_id(const std::string& id, const std::string& where) {
  const bool control = std::any_of(id.begin(), id.end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7F;
  });
  if (id == "." || id == ".." || id.size() > 255 || id.find('/') != std::string::npos || control) {
    throw Error(
        fmt::format("{}: id \"{}\" is not one folder name (no '/', no control characters, not "
                    ". or .., at most 255 bytes)",
                    where, id));
  }
}

}  // namespace

std::optional<FrameRequest> parse_frame_request(const std::string& line, const std::string& source,
                                                int64_t number, int64_t index) {
  const std::string where = fmt::format("{}:{}", source, number);
  check_text(line, where);
  const size_t first = line.find_first_not_of(" \t\r");
  if (first == std::string::npos || line[first] == '#') return std::nullopt;
  std::string text = line.substr(first);
  while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t')) {
    text.pop_back();
  }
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

std::optional<std::string> read_request_line(std::istream& in, size_t limit, bool* too_long) {
  std::string line;
  *too_long = false;
  std::streambuf* buffer = in.rdbuf();
  for (;;) {
    const int c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      if (line.empty() && !*too_long) return std::nullopt;
      return line;
    }
    if (c == '\n') return line;
    if (line.size() < limit) {
      line.push_back(static_cast<char>(c));
    } else {
      *too_long = true;
    }
  }
}

void RequestIds::claim(const std::string& id, const std::string& where, int64_t line) {
  constexpr size_t kKept = 65536;
  if (const auto it = lines_.find(id); it != lines_.end()) {
    throw Error(
        fmt::format("{}: id \"{}\" was served already (line {}): its outputs would overwrite that "
                    "request's; give each request its own id",
                    where, id, it->second));
  }
  lines_.emplace(id, line);
  order_.push_back(id);
  if (order_.size() > kKept) {
    lines_.erase(order_.front());
    order_.pop_front();
  }
}

}  // namespace tristereo
