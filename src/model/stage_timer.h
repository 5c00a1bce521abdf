#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tristereo {

// Wall time per stage of the forward passes run on this thread while it is alive (the
// benchmark's per-stage figures). Stages do not nest in TriStereoNet, so each adds its own time.
class StageTimer {
 public:
  StageTimer();
  ~StageTimer();
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

  // Seconds per stage, in the order stages were first entered.
  const std::vector<std::pair<std::string, double>>& seconds() const { return seconds_; }

 private:
  friend class TimedScope;
  void add(const std::string& stage, double s);
  std::vector<std::pair<std::string, double>> seconds_;
  StageTimer* previous_ = nullptr;
};

// Times the stage it lives in for the active StageTimer; costs a pointer check when none is.
class TimedScope {
 public:
  explicit TimedScope(const std::string& name);
  ~TimedScope();
  TimedScope(const TimedScope&) = delete;
  TimedScope& operator=(const TimedScope&) = delete;

 private:
  std::string name_;
  int64_t start_ns_ = -1;
};

}  // namespace tristereo
