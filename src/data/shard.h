#pragma once

// One of N disjoint parts of a dataset, so that N processes — a Slurm job array, N containers —
// each run one part into its own --out: `--shard K/N`.

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

#include "data/datasets.h"

namespace tristereo {

struct Shard {
  int64_t index = 1, count = 1;  // the index-th of count parts, 1 <= index <= count
};

// "K/N" (decimal, 1 <= K <= N <= 1,000,000); throws Error naming `text` otherwise.
Shard parse_shard(const std::string& text);

// Samples [begin, end) of `whole`, in its order, under their own ids.
class DatasetPart : public Dataset {
 public:
  DatasetPart(const Dataset& whole, size_t begin, size_t end);
  size_t size() const override { return end_ - begin_; }
  Sample get(size_t index) const override { return whole_.get(begin_ + index); }
  Sample test_view(size_t index) const override { return whole_.test_view(begin_ + index); }
  std::string kind() const override { return whole_.kind(); }
  size_t begin() const { return begin_; }  // in `whole`

 private:
  const Dataset& whole_;
  size_t begin_, end_;
};

// Shard `s` of the first `limit` samples of `whole` (0: all): the contiguous block
// [floor((K - 1) n / N), floor(K n / N)), so that a sequence's frames stay in order (seeded
// ranges, flicker) and the N shards cover each sample exactly once, differing in size by at most
// one. A shard may be empty where N exceeds the samples.
DatasetPart shard_of(const Dataset& whole, Shard s, size_t limit = 0);

// The same block of indices [begin, end) of n items, for a stream whose items are counted first.
std::pair<size_t, size_t> shard_range(size_t n, Shard s);

}  // namespace tristereo
