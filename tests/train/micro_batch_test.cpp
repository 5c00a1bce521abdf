#include "train/micro_batch.h"

#include <gtest/gtest.h>

#include <numeric>

#include "core/error.h"
#include "plane_dataset.h"

namespace tristereo {
namespace {

StageConfig plain_stage() {
  StageConfig st;
  st.name = "planes";
  st.crop_height = 32;
  st.crop_width = 64;
  st.batch = 2;
  return st;
}

TEST(MicroBatch, TheSameSeedAndSlotDrawTheSameBatchAndOthersDiffer) {
  const testing::PlaneDataset data(4);
  const StageConfig st = plain_stage();
  const std::vector<int64_t> order{3, 1, 0, 2};
  bool pair = true;
  const Batch a = micro_batch(data, st, ModelConfig{}, order, 11, 0, pair);
  EXPECT_FALSE(pair);  // no pair share
  EXPECT_EQ(a.left.size(0), 2);
  EXPECT_EQ(a.left.size(2), 32);
  EXPECT_EQ(a.left.size(3), 64);
  const Batch b = micro_batch(data, st, ModelConfig{}, order, 11, 0, pair);
  EXPECT_TRUE(torch::equal(a.left, b.left));
  EXPECT_TRUE(torch::equal(a.disparity, b.disparity));
  const Batch c = micro_batch(data, st, ModelConfig{}, order, 11, 2, pair);  // slots 2, 3
  EXPECT_FALSE(torch::equal(a.left, c.left));
}

TEST(MicroBatch, APairShareOfOneFeedsTheRightViewAsMiddle) {
  const testing::PlaneDataset data(2);
  StageConfig st = plain_stage();
  st.pair_share = 1;
  bool pair = false;
  const Batch b = micro_batch(data, st, ModelConfig{}, {0, 1}, 5, 0, pair);
  EXPECT_TRUE(pair);
  EXPECT_TRUE(torch::equal(b.middle, b.right));
}

TEST(MicroBatch, ACropLargerThanTheSampleIsAnErrorNamingStageAndSample) {
  const testing::PlaneDataset data(1);
  StageConfig st = plain_stage();
  st.crop_width = 128;  // the planes are 96 wide
  std::mt19937_64 rng(1);
  try {
    training_sample(data, 0, st, rng);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stage 'planes': sample 'plane0' (96x48) is smaller"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tristereo
