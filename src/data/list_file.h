#pragma once

#include <string>
#include <vector>

namespace tristereo {

// One sample line of a list file: whitespace-separated paths relative to a data root.
struct ListEntry {
  int line = 0;  // 1-based, for error messages
  std::vector<std::string> fields;
};

// Reads a list file as the official TriStereoNet splits are written: one sample per line, blank
// lines and '#' comments skipped. Every line must have between min_fields and max_fields
// fields; otherwise Error "<file>:<line>: expected ..., found N" with `layout` describing them.
std::vector<ListEntry> read_list_file(const std::string& path, size_t min_fields, size_t max_fields,
                                      const std::string& layout);
// The same on a list file's text; `path` names it in errors.
std::vector<ListEntry> parse_list(const std::string& text, const std::string& path,
                                  size_t min_fields, size_t max_fields, const std::string& layout);

}  // namespace tristereo
