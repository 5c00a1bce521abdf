#pragma once

#include <CLI/CLI.hpp>

namespace tristereo::app {

// Checks of numeric options, with errors in words ("--threads: must be at least 1"). Every one
// refuses NaN and infinities: CLI11's Range lets NaN through, since every comparison with it is
// false, and a NaN option then spreads through the result as if it were a value.
CLI::Validator between(double lo, double hi);  // lo <= v <= hi
CLI::Validator at_least(double lo);            // v >= lo
CLI::Validator above(double lo);               // v > lo

// Every numeric option of `app` and its commands reads decimal text only: "0x10", "010" (an
// integer's octal), "inf" and "nan" are errors in words, not 16, 8 or a non-number.
void decimal_numbers_only(CLI::App& app);

}  // namespace tristereo::app
