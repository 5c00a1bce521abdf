#include "core/bounded_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace tristereo {
namespace {

TEST(BoundedQueue, KeepsOrderHoldsAtMostItsCapacityAndEndsWhenClosed) {
  BoundedQueue<int> q(2);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (int i = 0; i < 100; ++i) {
      ASSERT_TRUE(q.push(i));
      ++pushed;
    }
    q.close();
  });
  std::vector<int> got;
  while (std::optional<int> v = q.pop()) {
    // The producer is at most the capacity (and the one it is pushing) ahead of the consumer.
    EXPECT_LE(pushed.load() - static_cast<int>(got.size()), 3);
    got.push_back(*v);
  }
  producer.join();
  ASSERT_EQ(got.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(got[i], i);
  EXPECT_FALSE(q.push(7));  // closed
  EXPECT_FALSE(q.pop().has_value());
}

TEST(BoundedQueue, ClosingWakesAProducerWaitingOnAFullQueue) {
  BoundedQueue<int> q(1);
  ASSERT_TRUE(q.push(1));
  std::atomic<bool> returned{false}, result{true};
  std::thread producer([&] {
    result = q.push(2);  // waits: the queue is full
    returned = true;
  });
  q.close();
  producer.join();
  EXPECT_TRUE(returned);
  EXPECT_FALSE(result);
  EXPECT_EQ(q.pop().value_or(0), 1);  // what was queued before the close is still drained
  EXPECT_FALSE(q.pop().has_value());
}

TEST(BoundedQueue, PushLatestNeverWaitsAndKeepsTheNewestItems) {
  BoundedQueue<int> q(1);
  EXPECT_EQ(q.push_latest(1), 0);
  EXPECT_EQ(q.push_latest(2), 1);  // 1 made room
  EXPECT_EQ(q.push_latest(3), 1);
  EXPECT_EQ(q.pop().value_or(0), 3);
  BoundedQueue<int> two(2);
  for (int i = 1; i <= 5; ++i) two.push_latest(i);
  EXPECT_EQ(two.pop().value_or(0), 4);
  EXPECT_EQ(two.pop().value_or(0), 5);
  two.close();
  EXPECT_EQ(two.push_latest(6), 0);
  EXPECT_FALSE(two.pop().has_value());
}

}  // namespace
}  // namespace tristereo
