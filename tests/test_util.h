#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"

namespace tristereo::testing {

// The message of the Error `f` throws ("" where it throws none); any other exception goes on, and
// fails the test: every refusal is an Error, which names the file or value.
template <typename F>
std::string thrown_message(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

inline std::string source_path(const std::string& rel) {
  return std::string(TRISTEREO_SOURCE_DIR) + "/" + rel;
}

// A text file's whole contents ("" where it cannot be read).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Debian's python3 (with python3-torch); another python3 earlier on PATH may lack torch.
inline const char* kPython = "/usr/bin/python3";

inline bool python_torch_available() {
  static const bool available =
      std::system((std::string(kPython) + " -c 'import torch' >/dev/null 2>&1").c_str()) == 0;
  return available;
}

// Runs `/usr/bin/python3 <args>`; returns the exit status.
inline int run_python(const std::string& args) {
  const std::string cmd = std::string(kPython) + " " + args;
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A fresh directory under the build tree's temp area, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("tristereo_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

#define TRISTEREO_REQUIRE_PYTHON_TORCH()                                                 \
  do {                                                                                   \
    if (!::tristereo::testing::python_torch_available())                                 \
      GTEST_SKIP() << "python3-torch is not installed (run scripts/setup.sh); skipping"; \
  } while (0)

}  // namespace tristereo::testing
