#pragma once

#include <string>

namespace tristereo {

// Why `text` is not a number written in decimal ("" where it is): strtod and CLI11 would also read
// hexadecimal ("0x10" as 16), "inf" and "nan", and CLI11 an integer's leading 0 as octal ("010" as
// 8). `integer`: a whole number only.
std::string decimal_text(const std::string& text, bool integer);

// The finite number `text` writes in decimal; else an Error "<name>: <why>" (decimal_text's, or
// beyond what a double holds).
double decimal_number(const std::string& text, bool integer, const std::string& name);

}  // namespace tristereo
