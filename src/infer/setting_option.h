#pragma once

// A setting a user gives, bound once: its name, what it takes, its help and the one check of a
// value, as a row of a table over one settings struct (method_options.h: the classical methods';
// predictor_options.h: the network's). The command line (--name-with-dashes), the ROS node
// (~name) and Python (name=...) bind every row of a table the same way, so each front end takes
// the same settings with the same bounds and the same error text.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/number_text.h"

namespace tristereo {

enum class OptionType { kSwitch, kInteger, kReal, kName, kFile };

template <class Settings>
struct SettingOption {
  std::string name;  // snake_case: ~name, name=; --name-with-dashes (a switch: --no-name too)
  OptionType type;
  std::string takes;  // what a value may be, for help and errors: "between 0 and 16"
  std::string help;
  // A front end that chooses it for each run itself (eval's variants) leaves it out.
  bool per_run = false;
  // Sets the value `text` writes, checked; an Error "<shown>: must be <takes>, not <text>"
  // otherwise (<shown>: the front end's name of the option, e.g. "--census-weight").
  std::function<void(Settings&, const std::string& text, const std::string& shown)> set;
  std::function<std::string(const Settings&)> text;  // the value as set would read it
};

// The one error text of a refused value.
[[noreturn]] inline void refuse_setting(const std::string& shown, const std::string& takes,
                                        const std::string& text) {
  throw Error(fmt::format("{}: must be {}, not {}", shown, takes, text));
}

// "--census-weight" for "census_weight".
inline std::string command_line_flag(const std::string& name) {
  std::string flag = "--" + name;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

// The text of a switch's value: "true" or "false"; a switch's set takes those, "1" and "0".
inline const char* switch_text(bool on) { return on ? "true" : "false"; }

// A number in [lo, hi] at the field `field(settings)` gives (a generic lambda returning a
// reference: `[](auto& s) -> auto& { return s.refinement.sigma; }`); `zero_too`: 0 (off) as
// well, below lo; `odd`: only odd ones (a window's side) besides 0; `above_lo`: lo itself
// excluded.
struct NumberBounds {
  double lo, hi;
  bool zero_too = false, odd = false, above_lo = false;
};

template <class Settings, class Field>
SettingOption<Settings> number_setting(std::string name, Field field, NumberBounds b,
                                       std::string help) {
  using T = std::decay_t<decltype(field(std::declval<Settings&>()))>;
  constexpr bool integer = std::is_integral_v<T>;
  std::string takes =
      b.above_lo ? fmt::format("above {:g} and at most {:g}", b.lo, b.hi)
                 : fmt::format("{}between {:g} and {:g}",
                               b.odd ? "odd " : (integer ? "a whole number " : ""), b.lo, b.hi);
  if (b.zero_too) takes = (b.odd ? "0 (off) or " : "0 or ") + takes;
  auto set = [=](Settings& s, const std::string& text, const std::string& shown) {
    const double v = decimal_number(text, integer, shown);
    const bool in_range =
        (b.above_lo ? v > b.lo : v >= b.lo) && v <= b.hi && (!b.odd || std::fmod(v, 2) != 0);
    if (!in_range && !(b.zero_too && v == 0)) refuse_setting(shown, takes, text);
    field(s) = static_cast<T>(v);
  };
  auto text = [field](const Settings& s) { return fmt::format("{}", field(s)); };
  return {std::move(name),
          integer ? OptionType::kInteger : OptionType::kReal,
          std::move(takes),
          std::move(help),
          false,
          set,
          text};
}

// One of `names`, stored by `store`.
template <class Settings>
SettingOption<Settings> choice_setting(std::string name, const std::vector<std::string>& names,
                                       std::string help, bool per_run,
                                       std::function<void(Settings&, const std::string&)> store,
                                       std::function<std::string(const Settings&)> text) {
  std::string takes = names.back();
  if (names.size() > 1) {
    takes = fmt::format("{} or {}", fmt::join(names.begin(), names.end() - 1, ", "), takes);
  }
  auto set = [=](Settings& s, const std::string& value, const std::string& shown) {
    if (std::find(names.begin(), names.end(), value) == names.end()) {
      refuse_setting(shown, takes, "'" + value + "'");
    }
    store(s, value);
  };
  return {
      std::move(name), OptionType::kName, std::move(takes), std::move(help), per_run, set, text};
}

// A file's name, or one of the words `takes` lists ("bundled or a file"): any text but an empty
// one, stored by `store` (the file is read when the settings are loaded).
template <class Settings>
SettingOption<Settings> file_setting(std::string name, std::string takes, std::string help,
                                     std::function<void(Settings&, const std::string&)> store,
                                     std::function<std::string(const Settings&)> text) {
  auto set = [=](Settings& s, const std::string& value, const std::string& shown) {
    if (value.empty()) refuse_setting(shown, takes, "empty");
    store(s, value);
  };
  return {std::move(name), OptionType::kFile, std::move(takes), std::move(help), false, set, text};
}

template <class Settings>
std::vector<std::string> setting_names(const std::vector<SettingOption<Settings>>& rows) {
  std::vector<std::string> names;
  for (const SettingOption<Settings>& o : rows) names.push_back(o.name);
  return names;
}

// The row `name` names; an Error "<shown>: unknown (the settings are ...)" otherwise.
template <class Settings>
const SettingOption<Settings>& find_setting(const std::vector<SettingOption<Settings>>& rows,
                                            const std::string& name, const std::string& shown) {
  for (const SettingOption<Settings>& o : rows) {
    if (o.name == name) return o;
  }
  throw Error(fmt::format("{}: unknown (the settings are {})", shown,
                          fmt::join(setting_names(rows), ", ")));
}

}  // namespace tristereo
