#pragma once

// JSON text as every file and request of the tool is read (rig descriptions, recipes, model
// files, requests): strict where nlohmann's parser is lenient.

#include <string>

#include <nlohmann/json.hpp>

namespace tristereo {

// The JSON value of `text`. Throws Error naming `origin` where it is not valid JSON (or holds a
// number out of double's range) — "ORIGIN: not valid JSON (...)" — or where one object gives a
// key twice, which the parser would silently settle by keeping the last, or where it nests more
// than 64 levels deep (found by fuzz.sh: a recipe nested 6,000 deep overflowed the stack).
nlohmann::json parse_json_text(const std::string& text, const std::string& origin);

}  // namespace tristereo
