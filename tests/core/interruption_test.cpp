#include "core/interruption.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

namespace tristereo {
namespace {

TEST(Interruption, TheInnermostScopeChecksOnItsOwnThreadOnly) {
  check_interruption();  // no scope: nothing
  int outer = 0, inner = 0;
  {
    InterruptionScope a([&] { ++outer; });
    check_interruption();
    {
      InterruptionScope b([&] { ++inner; });
      check_interruption();
      check_interruption();
      // Another thread has no scope of its own.
      std::thread([] { check_interruption(); }).join();
    }
    check_interruption();  // the outer one again
  }
  check_interruption();  // none again
  EXPECT_EQ(outer, 2);
  EXPECT_EQ(inner, 2);
}

TEST(Interruption, WhatTheCheckThrowsEndsTheComputation) {
  InterruptionScope scope([] { throw std::runtime_error("interrupted"); });
  int steps = 0;
  auto computation = [&] {
    for (int i = 0; i < 10; ++i) {
      check_interruption();
      ++steps;
    }
  };
  EXPECT_THROW(computation(), std::runtime_error);
  EXPECT_EQ(steps, 0);
}

}  // namespace
}  // namespace tristereo
