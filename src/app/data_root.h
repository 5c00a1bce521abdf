#pragma once

// Where tristereo's data lie for the command line and the Python module alike.

#include <string>

namespace tristereo::app {

// Where data/ (bundled weights, demo and sample data), python/ and bench/ lie: <prefix>/share/
// tristereo of an installed tool or module (`cmake --install`; the prefix may be moved), else
// the source tree this binary was built from.
std::string data_root();

// The bundled weights file (data/weights/ of data_root()); throws Error when missing.
std::string bundled_weights_path();

}  // namespace tristereo::app
