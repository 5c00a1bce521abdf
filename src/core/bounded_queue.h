#pragma once

// A queue of at most `capacity` items between the stages of a pipeline (one thread each side):
// push waits while it is full, pop while it is empty; close() ends it, after which pop drains
// what is left and then returns nothing, and push returns false. Memory stays bounded however
// fast either side runs. A live source that must not wait (a camera) pushes with push_latest:
// the oldest waiting item makes room, so the consumer always takes the newest.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace tristereo {

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity > 0 ? capacity : 1) {}

  bool push(T item) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }

  // Never waits: where the queue is full its oldest item makes room. Returns the number of items
  // so discarded (0 or 1); after close() it queues nothing and returns 0.
  int push_latest(T item) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) return 0;
    int discarded = 0;
    if (items_.size() >= capacity_) {
      items_.pop_front();
      discarded = 1;
    }
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return discarded;
  }

  std::optional<T> pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return item;
  }

  void close() {
    const std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

 private:
  const size_t capacity_;
  std::deque<T> items_;
  bool closed_ = false;
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
};

}  // namespace tristereo
