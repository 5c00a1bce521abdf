#include "app/option_checks.h"

#include <cstdlib>
#include <functional>
#include <string>

#include <fmt/format.h>

#include "core/number_text.h"

namespace tristereo::app {
namespace {

// A validator of the option's text as a finite number that `ok` accepts, else `words`.
CLI::Validator number_check(std::function<bool(double)> ok, const std::string& words,
                            const std::string& description) {
  return CLI::Validator(
      [ok, words](std::string& text) -> std::string {
        if (std::string why = decimal_text(text, false); !why.empty()) return why;
        const double v = std::strtod(text.c_str(), nullptr);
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
