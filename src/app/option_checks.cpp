#include "app/option_checks.h"

#include <cmath>
#include <functional>
#include <string>

#include <fmt/format.h>

namespace tristereo::app {
namespace {

// A validator of the option's text as a finite number that `ok` accepts, else `words`.
CLI::Validator number_check(std::function<bool(double)> ok, const std::string& words,
                            const std::string& description) {
  return CLI::Validator(
      [ok, words](std::string& text) -> std::string {
        double v = 0;
        try {
          size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "'" + text + "' is not a number";
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (!std::isfinite(v)) return "must be a finite number, not " + text;
        if (!ok(v)) return "must be " + words + ", not " + text;
        return {};
      },
      description);
}

}  // namespace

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
