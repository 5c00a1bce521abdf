#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace tristereo {

// A one-line progress bar with rate and ETA on stderr; redrawn in place on a terminal, printed
// every ~10 % otherwise (logs stay readable). Thread-compatible, not thread-safe: call `advance`
// from one thread.
class ProgressBar {
 public:
  ProgressBar(std::string label, int64_t total, std::string unit = "it");
  ~ProgressBar();

  void advance(int64_t n = 1, const std::string& status = "");
  void finish();

 private:
  void draw(bool force);

  std::string label_, unit_, status_;
  int64_t total_, done_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool tty_, finished_ = false;
  int64_t last_decile_ = -1;
  int64_t last_printed_ = -1;
};

// "1h02m", "3m05s", "12.3s"
std::string format_duration(double seconds);

}  // namespace tristereo
