#include "core/json_text.h"

#include <set>
#include <vector>

#include "core/error.h"

namespace tristereo {

namespace {

struct DuplicateKey {
  std::string key;
};
struct TooDeep {};

// Deeper than any file of the tool's: nlohmann's printing and destruction recurse per level.
constexpr int kMaxDepth = 64;

}  // namespace

nlohmann::json parse_json_text(const std::string& text, const std::string& origin) {
  using json = nlohmann::json;
  std::vector<std::set<std::string>> keys;  // of each object open at this point
  const json::parser_callback_t strict = [&keys](int depth, json::parse_event_t event,
                                                 json& parsed) {
    if (depth > kMaxDepth) throw TooDeep{};
    if (event == json::parse_event_t::object_start) keys.emplace_back();
    if (event == json::parse_event_t::object_end) keys.pop_back();
    if (event == json::parse_event_t::key &&
        !keys.back().insert(parsed.get<std::string>()).second) {
      throw DuplicateKey{parsed.get<std::string>()};
    }
    return true;
  };
  try {
    return json::parse(text, strict);
  } catch (const json::exception& e) {  // parse errors, and numbers out of range
    throw Error(origin + ": not valid JSON (" + e.what() + ")");
  } catch (const TooDeep&) {
    throw Error(origin + ": nested more than " + std::to_string(kMaxDepth) + " levels deep");
  } catch (const DuplicateKey& d) {
    throw Error(origin + ": the key \"" + d.key + "\" is given twice in one object");
  }
}

}  // namespace tristereo
