#include "app/option_checks.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <regex>
#include <string>

#include <fmt/format.h>

namespace tristereo::app {
namespace {

// Why `text` is not a number written in decimal ("" where it is): strtod and CLI11 would also
// read hexadecimal ("0x10" as 16), "inf" and "nan", and CLI11 an integer's leading 0 as octal
// ("010" as 8).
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
  return {};
}

// A validator of the option's text as a finite number that `ok` accepts, else `words`.
CLI::Validator number_check(std::function<bool(double)> ok, const std::string& words,
                            const std::string& description) {
  return CLI::Validator(
      [ok, words](std::string& text) -> std::string {
        if (std::string why = decimal_text(text, false); !why.empty()) return why;
        errno = 0;
        const double v = std::strtod(text.c_str(), nullptr);
        if (errno == ERANGE) {
          return "'" + text + "' is " +
                 (std::fabs(v) < 1 ? "too small to hold (below 1e-308: give 0 or a larger value)"
                                   : "too large to hold (above 1e308)");
        }
        if (!ok(v)) return "must be " + words + ", not " + text;
        return {};
      },
      description);
}

}  // namespace

void decimal_numbers_only(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    const std::string type = option->get_type_name();
    const bool integer = type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0;
    if (!integer && type.rfind("FLOAT", 0) != 0) continue;
    option->check(
        CLI::Validator([integer](std::string& text) { return decimal_text(text, integer); }, ""));
  }
  for (CLI::App* command : app.get_subcommands({})) decimal_numbers_only(*command);
}

CLI::Validator between(double lo, double hi) {
  const std::string words = fmt::format("between {:g} and {:g}", lo, hi);
  return number_check([lo, hi](double v) { return v >= lo && v <= hi; }, words,
                      fmt::format("in [{:g}, {:g}]", lo, hi));
}

CLI::Validator at_least(double lo) {
  return number_check([lo](double v) { return v >= lo; }, fmt::format("at least {:g}", lo),
                      fmt::format(">= {:g}", lo));
}

CLI::Validator above(double lo) {
  return number_check([lo](double v) { return v > lo; }, fmt::format("above {:g}", lo),
                      fmt::format("> {:g}", lo));
}

}  // namespace tristereo::app
