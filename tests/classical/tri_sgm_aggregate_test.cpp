#include "classical/tri_sgm.h"

#include <gtest/gtest.h>

#include <random>

#include "random_grey.h"

namespace tristereo {
namespace {

using testing::random_grey;

TEST(TriSgm, FastAggregationEqualsTheReferenceExactly) {
  std::mt19937 rng(4);
  for (const cv::Size size : {cv::Size(37, 23), cv::Size(1, 9), cv::Size(15, 1)}) {
    for (int threads : {1, 2}) {
      TriSgmOptions o;
      o.maxdisp = 24;
      o.threads = threads;
      Volume<uint8_t> cost(size.height, size.width, o.maxdisp);
      for (auto& c : cost.data) c = static_cast<uint8_t>(rng() % 127);
      const cv::Mat grey = random_grey(size.height, size.width, 9);
      const Volume<uint16_t> fast = tri_sgm_aggregate(cost, grey, o);
      o.kernel = TriSgmKernel::kReference;
      const Volume<uint16_t> reference = tri_sgm_aggregate(cost, grey, o);
      ASSERT_EQ(fast.data, reference.data) << size << " threads " << threads;
    }
  }
}
}  // namespace
}  // namespace tristereo
