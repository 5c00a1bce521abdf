#include "infer/memory_estimate.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace tristereo {
namespace {

TEST(MemoryEstimate, GrowsWithPixelsAndRangeAndRefusesWhatExceedsTheBudget) {
  // Within a fifth of the peaks it was fitted to (docs/speed.md): 1,053 MB for the network and
  // 383 MB for tri-sgm at 640x480, maxdisp 128; 3,225 MB for the network at 1280x960.
  const double mb = 1024.0 * 1024.0;
  EXPECT_NEAR(network_peak_bytes(640 * 480, 128) / mb, 1053, 0.2 * 1053);
  EXPECT_NEAR(network_peak_bytes(1280 * 960, 128) / mb, 3225, 0.2 * 3225);
  EXPECT_NEAR(tri_sgm_peak_bytes(640 * 480, 128) / mb, 383, 0.2 * 383);
  EXPECT_GT(network_peak_bytes(640 * 480, 256), network_peak_bytes(640 * 480, 128));
  EXPECT_GT(tri_sgm_peak_bytes(1280 * 960, 128), tri_sgm_peak_bytes(640 * 480, 128));
  // A 6000 x 4000 triple at maxdisp 192 is refused on any machine of today's sizes.
  EXPECT_GT(network_peak_bytes(6000.0 * 4000, 192), 64.0 * 1024 * mb);
  EXPECT_NO_THROW(check_memory(100 * mb, 200 * mb, "x", "y"));
  EXPECT_NO_THROW(check_memory(100 * mb, 0, "x", "y"));  // no budget known: no check
  try {
    check_memory(3 * 1024 * mb, 2 * 1024 * mb, "the network on 6000x4000", "give less");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the network on 6000x4000 needs about 3.0 GB"), std::string::npos) << m;
    EXPECT_NE(m.find("2.0 GB"), std::string::npos) << m;
    EXPECT_NE(m.find("give less"), std::string::npos) << m;
  }
  EXPECT_EQ(memory_budget_bytes(512), 512 * mb);
  EXPECT_GT(available_memory_bytes(), 0);  // Linux: /proc/meminfo
  EXPECT_GT(peak_resident_bytes(), 0);
}

}  // namespace
}  // namespace tristereo
