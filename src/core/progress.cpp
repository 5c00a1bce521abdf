#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace tristereo {

std::string format_duration(double s) {
  if (s < 60) return fmt::format("{:.1f}s", s);
  const int64_t total = static_cast<int64_t>(s + 0.5);
  if (total < 3600) return fmt::format("{}m{:02d}s", total / 60, static_cast<int>(total % 60));
  return fmt::format("{}h{:02d}m", total / 3600, static_cast<int>((total % 3600) / 60));
}

ProgressBar::ProgressBar(std::string label, int64_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_),
      tty_(isatty(STDERR_FILENO) != 0) {
  draw(true);
}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::advance(int64_t n, const std::string& status) {
  done_ += n;
  if (!status.empty()) status_ = status;
  draw(false);
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  draw(true);
  if (tty_) std::fputc('\n', stderr);
}

void ProgressBar::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int64_t decile = total_ > 0 ? done_ * 10 / total_ : 0;
  if (tty_) {
    if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  } else if (decile == last_decile_ && (!force || done_ == last_printed_)) {
    return;  // logs: one line per tenth, none repeated
  }
  last_printed_ = done_;
  last_draw_ = now;
  last_decile_ = decile;
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  const double frac = total_ > 0 ? static_cast<double>(done_) / total_ : 0.0;
  constexpr int kWidth = 24;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '.');
  std::string eta = rate > 0 && done_ < total_ ? format_duration((total_ - done_) / rate) : "-";
  std::string line = fmt::format("{} [{}] {}/{} {:.2f} {}/s, {} elapsed, ETA {}{}", label_, bar,
                                 done_, total_, rate, unit_, format_duration(elapsed), eta,
                                 status_.empty() ? "" : "  " + status_);
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
  } else if (!(finished_ && done_ == 0)) {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

}  // namespace tristereo
