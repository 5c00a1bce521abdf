#include "model/stage_timer.h"

#include <chrono>

namespace tristereo {

namespace {
thread_local StageTimer* g_timer = nullptr;

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

StageTimer::StageTimer() : previous_(g_timer) { g_timer = this; }

StageTimer::~StageTimer() { g_timer = previous_; }

void StageTimer::add(const std::string& stage, double s) {
  for (auto& [name, total] : seconds_) {
    if (name == stage) {
      total += s;
      return;
    }
  }
  seconds_.emplace_back(stage, s);
}

TimedScope::TimedScope(const std::string& name) {
  if (!g_timer) return;
  name_ = name;
  start_ns_ = now_ns();
}

TimedScope::~TimedScope() {
  if (g_timer && start_ns_ >= 0) g_timer->add(name_, (now_ns() - start_ns_) * 1e-9);
}

}  // namespace tristereo
