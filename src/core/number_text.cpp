#include "core/number_text.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <regex>

#include "core/error.h"

namespace tristereo {

std::string decimal_text(const std::string& text, bool integer) {
  static const std::regex decimal(R"([+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?)"),
      whole(R"([+-]?(0|[1-9]\d*))"), not_finite(R"([+-]?(nan|inf|infinity))", std::regex::icase),
      prefixed(R"([+-]?0[xXbBoO].*)"), leading_zero(R"([+-]?0\d+)");
  if (std::regex_match(text, not_finite)) return "must be a finite number, not " + text;
  if (std::regex_match(text, prefixed) || (integer && std::regex_match(text, leading_zero))) {
    return "'" + text + "' is not a decimal number (write it in decimal, without a leading 0)";
  }
  if (!std::regex_match(text, integer ? whole : decimal)) {
    return "'" + text + "' is not " + (integer ? "a whole number" : "a number");
  }
  errno = 0;
  const double v = std::strtod(text.c_str(), nullptr);
  if (errno == ERANGE) {
    return "'" + text + "' is " +
           (std::fabs(v) < 1 ? "too small to hold (below 1e-308: give 0 or a larger value)"
                             : "too large to hold (above 1e308)");
  }
  return {};
}

double decimal_number(const std::string& text, bool integer, const std::string& name) {
  if (std::string why = decimal_text(text, integer); !why.empty()) throw Error(name + ": " + why);
  return std::strtod(text.c_str(), nullptr);
}

}  // namespace tristereo
