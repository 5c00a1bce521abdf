#include "data/list_file.h"

#include <sstream>

#include "core/error.h"
#include "core/file_util.h"

namespace tristereo {

std::vector<ListEntry> read_list_file(const std::string& path, size_t min_fields, size_t max_fields,
                                      const std::string& layout) {
  // A list may come down a pipe (another process's output), up to 256 MiB: millions of lines.
  return parse_list(read_text_file(path, "a list file", size_t{256} << 20, /*pipe_ok=*/true), path,
                    min_fields, max_fields, layout);
}

std::vector<ListEntry> parse_list(const std::string& text, const std::string& path,
                                  size_t min_fields, size_t max_fields, const std::string& layout) {
  std::istringstream in(text);
  std::vector<ListEntry> entries;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream s(line);
    ListEntry e{number, {}};
    for (std::string f; s >> f;) e.fields.push_back(f);
    if (e.fields.empty()) continue;
    if (e.fields.size() < min_fields || e.fields.size() > max_fields) {
      const std::string count = min_fields == max_fields
                                    ? std::to_string(min_fields)
                                    : std::to_string(min_fields) + "-" + std::to_string(max_fields);
      throw Error(path + ":" + std::to_string(number) + ": expected " + count + " fields (" +
                  layout + "), found " + std::to_string(e.fields.size()));
    }
    entries.push_back(std::move(e));
  }
  if (entries.empty()) throw Error(path + ": list file has no samples");
  return entries;
}

}  // namespace tristereo
