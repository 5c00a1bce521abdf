#pragma once

// Frames of several cameras matched by their capture stamps. Cameras of one rig publish each
// frame on its own topic, and the frames arrive in any order, late or not at all; a set is the
// newest frame of each stream whose stamps all lie within `tolerance` seconds of each other.
// Frames older than a matched set can no longer be fused and are discarded, counted per stream,
// so a consumer can tell a camera that drops frames from one whose clock is off.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "core/error.h"

namespace tristereo {

template <class Frame>
class StampMatcher {
 public:
  // `depth`: frames kept per stream while waiting for the others (the oldest are discarded).
  StampMatcher(int streams, double tolerance, int depth = 8)
      : tolerance_(tolerance), depth_(depth), waiting_(streams), discarded_(streams, 0) {
    if (streams < 1) throw Error("StampMatcher: at least one stream");
    if (!(tolerance >= 0) || !std::isfinite(tolerance)) {
      throw Error("StampMatcher: the stamp tolerance must be a finite number of seconds >= 0");
    }
    if (depth < 1) throw Error("StampMatcher: at least one frame per stream");
  }

  // Adds `stream`'s frame taken at `stamp` (seconds). Returns the set it completes, one frame
  // per stream in stream order, or nothing. A frame no newer than the last set's is discarded.
  std::optional<std::vector<Frame>> add(int stream, double stamp, Frame frame) {
    if (stream < 0 || stream >= static_cast<int>(waiting_.size())) {
      throw Error("StampMatcher: no stream " + std::to_string(stream));
    }
    if (stamp <= last_stamp_) {
      ++discarded_[stream];
      return std::nullopt;
    }
    std::deque<Waiting>& queue = waiting_[stream];
    queue.push_back({stamp, std::move(frame)});
    std::sort(queue.begin(), queue.end(),
              [](const Waiting& a, const Waiting& b) { return a.stamp < b.stamp; });
    if (static_cast<int>(queue.size()) > depth_) {
      queue.pop_front();
      ++discarded_[stream];
    }
    return match(stamp);
  }

  // Frames of each stream discarded without being part of a set.
  const std::vector<int64_t>& discarded() const { return discarded_; }
  int64_t sets() const { return sets_; }

 private:
  struct Waiting {
    double stamp;
    Frame frame;
  };

  // The set around `stamp`: each stream's frame nearest it, if their stamps span <= tolerance.
  std::optional<std::vector<Frame>> match(double stamp) {
    std::vector<size_t> chosen(waiting_.size());
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (size_t s = 0; s < waiting_.size(); ++s) {
      const std::deque<Waiting>& queue = waiting_[s];
      if (queue.empty()) return std::nullopt;
      size_t best = 0;
      for (size_t i = 1; i < queue.size(); ++i) {
        if (std::abs(queue[i].stamp - stamp) < std::abs(queue[best].stamp - stamp)) best = i;
      }
      chosen[s] = best;
      low = std::min(low, queue[best].stamp);
      high = std::max(high, queue[best].stamp);
    }
    if (high - low > tolerance_) return std::nullopt;
    std::vector<Frame> set;
    for (size_t s = 0; s < waiting_.size(); ++s) {
      std::deque<Waiting>& queue = waiting_[s];
      set.push_back(std::move(queue[chosen[s]].frame));
      // What came before the chosen frame can join no later set.
      discarded_[s] += static_cast<int64_t>(chosen[s]);
      queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(chosen[s]) + 1);
      while (!queue.empty() && queue.front().stamp <= high) {
        queue.pop_front();
        ++discarded_[s];
      }
    }
    last_stamp_ = high;
    ++sets_;
    return set;
  }

  double tolerance_;
  int depth_;
  std::vector<std::deque<Waiting>> waiting_;
  std::vector<int64_t> discarded_;
  double last_stamp_ = -std::numeric_limits<double>::infinity();
  int64_t sets_ = 0;
};

}  // namespace tristereo
