#include "core/stamp_matcher.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tristereo {
namespace {

using Matcher = StampMatcher<std::string>;

TEST(StampMatcher, MatchesFramesOfEqualOrNearStampsWhateverTheirOrderOfArrival) {
  Matcher m(3, 0.01);
  EXPECT_FALSE(m.add(0, 1.000, "L1"));
  EXPECT_FALSE(m.add(2, 1.004, "R1"));
  const auto first = m.add(1, 0.998, "M1");
  ASSERT_TRUE(first);
  EXPECT_EQ(*first, (std::vector<std::string>{"L1", "M1", "R1"}));
  // The next frame of Left arrives before the last one of Right: still matched.
  EXPECT_FALSE(m.add(0, 1.100, "L2"));
  EXPECT_FALSE(m.add(1, 1.100, "M2"));
  const auto second = m.add(2, 1.100, "R2");
  ASSERT_TRUE(second);
  EXPECT_EQ(*second, (std::vector<std::string>{"L2", "M2", "R2"}));
  EXPECT_EQ(m.sets(), 2);
  EXPECT_EQ(m.discarded(), (std::vector<int64_t>{0, 0, 0}));
}

TEST(StampMatcher, StampsFartherApartThanTheToleranceAreNotFusedAndTheirFramesAreCounted) {
  Matcher m(3, 0.01);
  m.add(0, 1.0, "L1");
  m.add(1, 1.5, "M1");  // half a second late: no set with L1
  EXPECT_FALSE(m.add(2, 1.0, "R1"));
  m.add(0, 2.0, "L2");
  m.add(1, 2.0, "M2");
  const auto set = m.add(2, 2.005, "R2");
  ASSERT_TRUE(set);
  EXPECT_EQ(*set, (std::vector<std::string>{"L2", "M2", "R2"}));
  // L1, M1 and R1 came before the set and can join none.
  EXPECT_EQ(m.discarded(), (std::vector<int64_t>{1, 1, 1}));
  // Frames older than the last set are discarded as they arrive.
  EXPECT_FALSE(m.add(1, 1.9, "M-late"));
  EXPECT_EQ(m.discarded()[1], 2);
}

TEST(StampMatcher, TheSpanOfTheWholeSetCountsNotEachStampsDistanceToTheNewest) {
  Matcher m(3, 0.01);
  m.add(0, 1.000, "L");
  m.add(1, 1.008, "M");
  // Within 0.01 of M but 0.016 from L.
  EXPECT_FALSE(m.add(2, 1.016, "R"));
  EXPECT_EQ(m.sets(), 0);
}

TEST(StampMatcher, KeepsAtMostDepthFramesPerStreamWhileTheOthersAreSilent) {
  Matcher m(2, 0.0, 3);
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(m.add(0, i, "L" + std::to_string(i)));
  EXPECT_EQ(m.discarded()[0], 7);
  const auto set = m.add(1, 8, "R8");
  ASSERT_TRUE(set);
  EXPECT_EQ(*set, (std::vector<std::string>{"L8", "R8"}));
  EXPECT_EQ(m.discarded()[0], 8);  // and L7, older than the set; L9 waits for its Right
  const auto next = m.add(1, 9, "R9");
  ASSERT_TRUE(next);
  EXPECT_EQ(next->front(), "L9");
}

TEST(StampMatcher, RefusesNonsenseSettingsAndStreams) {
  EXPECT_THROW(Matcher(0, 0.01), Error);
  EXPECT_THROW(Matcher(3, -1), Error);
  EXPECT_THROW(Matcher(3, std::nan("")), Error);
  EXPECT_THROW(Matcher(3, 0.01, 0), Error);
  Matcher m(2, 0.01);
  EXPECT_THROW(m.add(2, 1.0, "x"), Error);
  EXPECT_THROW(m.add(-1, 1.0, "x"), Error);
}

}  // namespace
}  // namespace tristereo
