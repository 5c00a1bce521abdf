#pragma once

// What `infer --stdin` reads: one frame a line, as a robot process writes it, naming the files
// of its views. A line is either
//   LEFT [MIDDLE] RIGHT                 paths split on tabs where the line holds one, else on
//                                       spaces (two paths: a stereo pair)
//   {"left": …, "middle": …, "right": …, "id": …}   a JSON object; middle and id optional
// Blank lines and lines starting with '#' are skipped.

#include <cstdint>
#include <optional>
#include <string>

namespace tristereo {

struct FrameRequest {
  std::string id;  // the folder its outputs go to under --out: the JSON id, else the frame index
  std::string left, middle, right;  // middle empty: a stereo pair
};

// Line `number` (from 1) of `source`, the `index`th frame (from 0) of the stream; nullopt for a
// line to skip. Throws Error naming source:number and what was expected: a count of paths other
// than 2 or 3, malformed JSON, an unknown or non-string key, an id that is not one folder name.
std::optional<FrameRequest> parse_frame_request(const std::string& line, const std::string& source,
                                                int64_t number, int64_t index);

}  // namespace tristereo
