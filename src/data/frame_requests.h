#pragma once

// What `infer --stdin` reads: one frame a line, as a robot process writes it, naming the files
// of its views. A line is either
//   LEFT [MIDDLE] RIGHT                 paths split on tabs where the line holds one, else on
//                                       spaces (two paths: a stereo pair)
//   {"left": …, "middle": …, "right": …, "id": …}   a JSON object; middle and id optional, or
//                                       "top" in middle's place: an L-shaped rig's Top view
// Blank lines and lines starting with '#' are skipped. A line is UTF-8 text without NUL bytes, of
// at most kMaxRequestBytes.

#include <cstdint>
#include <deque>
#include <istream>
#include <optional>
#include <string>
#include <unordered_map>

namespace tristereo {

struct FrameRequest {
  std::string id;  // the folder its outputs go to under --out: the JSON id, else the frame index
  std::string left, middle, right;  // middle empty: a stereo pair
  std::string top;                  // an L-shaped rig's Top view (JSON only; middle then empty)
};

inline constexpr size_t kMaxRequestBytes = 64 * 1024;

// The next line of `in` without its newline (nullopt at the end); a longer line than `limit`
// bytes is read to its end but only its first `limit` bytes kept, and `too_long` set.
std::optional<std::string> read_request_line(std::istream& in, size_t limit, bool* too_long);

// Line `number` (from 1) of `source`, the `index`th frame (from 0) of the stream; nullopt for a
// line to skip. Throws Error naming source:number and what was expected: a count of paths other
// than 2 or 3, malformed JSON, an unknown or non-string key, "middle" and "top" both, an id that
// is not one folder name.
std::optional<FrameRequest> parse_frame_request(const std::string& line, const std::string& source,
                                                int64_t number, int64_t index);

// The ids a stream has served, each naming its output folder: a second request with one of the
// last 65536 ids is refused rather than overwriting the first one's outputs.
class RequestIds {
 public:
  // Throws Error naming `where` and the line that took `id` first.
  void claim(const std::string& id, const std::string& where, int64_t line);

 private:
  std::unordered_map<std::string, int64_t> lines_;  // id -> the line that took it
  std::deque<std::string> order_;                   // oldest first
};

}  // namespace tristereo
