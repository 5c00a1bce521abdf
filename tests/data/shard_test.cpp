#include "data/shard.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace tristereo {
namespace {

// Samples whose id is their index, read on demand.
class Numbered : public Dataset {
 public:
  explicit Numbered(size_t n) : n_(n) {}
  size_t size() const override { return n_; }
  Sample get(size_t index) const override {
    Sample s;
    s.id = std::to_string(index);
    return s;
  }
  std::string kind() const override { return "numbered"; }

 private:
  size_t n_;
};

TEST(Shard, ShardsAreContiguousDisjointAndCoverEverySampleOnce) {
  for (size_t n : {0, 1, 7, 10, 1000}) {
    const Numbered whole(n);
    for (int64_t count : {1, 2, 3, 8, 13}) {
      std::vector<int> seen(n, 0);
      size_t smallest = n, largest = 0, next = 0;
      for (int64_t k = 1; k <= count; ++k) {
        const DatasetPart part = shard_of(whole, {k, count});
        EXPECT_EQ(part.begin(), next) << n << " " << k << "/" << count;
        next = part.begin() + part.size();
        smallest = std::min(smallest, part.size());
        largest = std::max(largest, part.size());
        for (size_t i = 0; i < part.size(); ++i) ++seen[std::stoul(part.get(i).id)];
      }
      EXPECT_EQ(next, n);
      EXPECT_LE(largest - std::min(smallest, largest), 1u) << n << " in " << count;
      for (size_t i = 0; i < n; ++i) EXPECT_EQ(seen[i], 1) << "sample " << i;
    }
  }
  // Of the first 10 of 1000: the limit comes first.
  const Numbered whole(1000);
  EXPECT_EQ(shard_of(whole, {2, 2}, 10).get(0).id, "5");
  EXPECT_EQ(shard_of(whole, {2, 2}, 10).size(), 5u);
}

TEST(Shard, TheShardIsKOfNInDecimal) {
  EXPECT_EQ(parse_shard("3/8").index, 3);
  EXPECT_EQ(parse_shard("3/8").count, 8);
  EXPECT_EQ(parse_shard("1/1").count, 1);
  for (const char* bad :
       {"0/4", "5/4", "3", "3/", "/4", "03/8", "0x1/2", "-1/2", "1/2/3", "2/2000000", " 1/2"}) {
    try {
      parse_shard(bad);
      FAIL() << bad << " was taken";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("--shard '") + bad + "'"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace tristereo
