#include "core/interruption.h"

#include <utility>

namespace tristereo {

namespace {

thread_local std::function<void()> current_check;

}  // namespace

InterruptionScope::InterruptionScope(std::function<void()> check)
    : previous_(std::exchange(current_check, std::move(check))) {}

InterruptionScope::~InterruptionScope() { current_check = std::move(previous_); }

void check_interruption() {
  if (current_check) current_check();
}

}  // namespace tristereo
