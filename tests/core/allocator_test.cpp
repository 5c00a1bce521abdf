#include "core/allocator.h"

#include <gtest/gtest.h>

namespace tristereo {
namespace {

TEST(Allocator, HugePagesAreAskedForBesideTheUsersTunablesAndNeverAgainstThem) {
  EXPECT_EQ(tunables_with_huge_pages(nullptr), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(tunables_with_huge_pages(""), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.arena_max=2"),
            "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
  // Already asked for (the process started again), or the user's own choice: left alone.
  EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.hugetlb=1"), "");
  EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.arena_max=2:glibc.malloc.hugetlb=0"), "");
}

}  // namespace
}  // namespace tristereo
