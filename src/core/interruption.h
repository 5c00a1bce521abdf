#pragma once

// Interruption points of long computations: the network calls check_interruption() before each
// of its layers, and a caller that can be interrupted (the Python module's Ctrl-C) installs, on
// its thread and for the duration of a call, the check that throws. Without a scope it does
// nothing. Per thread: two threads predicting with one network each keep their own.

#include <functional>

namespace tristereo {

class InterruptionScope {
 public:
  // `check` (empty: none) runs at every interruption point on this thread until the scope ends;
  // what it throws ends the computation there. Scopes nest; the innermost one checks.
  explicit InterruptionScope(std::function<void()> check);
  ~InterruptionScope();
  InterruptionScope(const InterruptionScope&) = delete;
  InterruptionScope& operator=(const InterruptionScope&) = delete;

 private:
  std::function<void()> previous_;
};

// Runs this thread's innermost check, if any.
void check_interruption();

}  // namespace tristereo
