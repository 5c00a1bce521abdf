#pragma once

#include <stdexcept>
#include <string>

namespace tristereo {

// The one exception type of the project: its message is meant for the user, so it says what was
// wrong, where (file, line, key) and what was expected.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tristereo
