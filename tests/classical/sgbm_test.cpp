#include "classical/sgbm.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "data/batch.h"
#include "data/datasets.h"
#include "metrics/disparity_metrics.h"
#include "test_util.h"

namespace tristereo {
namespace {

DisparityMetrics score(const cv::Mat& pred, const Sample& s) {
  return finalize(measure_disparity(map_to_tensor(pred), map_to_tensor(s.disparity.value),
                                    map_to_tensor(s.disparity.valid), 192)
                      .all);
}

TEST(Sgbm, NumberOfDisparitiesIsTheNextMultipleOf16AboveTenPercentMore) {
  EXPECT_EQ(sgbm_num_disparities(0), 16);
  EXPECT_EQ(sgbm_num_disparities(10), 16);    // 11
  EXPECT_EQ(sgbm_num_disparities(14.6), 32);  // 16.06
  EXPECT_EQ(sgbm_num_disparities(116), 128);  // 127.6
  EXPECT_EQ(sgbm_num_disparities(120), 144);  // 132
}

TEST(Sgbm, TsukubaBothPairsMatchTheGroundTruthOnTheWideScale) {
  const Sample s =
      make_middlebury_dataset(testing::source_path("data/samples/middlebury2001"), "", 2.0)->get(0);
  SgbmOptions o;
  o.num_disparities = 32;  // d_LR <= 30 px here
  o.pair = SgbmPair::kWide;
  const DisparityMetrics wide = score(sgbm_disparity(s.left, s.narrow_view(), s.right, o), s);
  o.pair = SgbmPair::kNarrow;
  o.num_disparities = 16;
  const cv::Mat narrow_map = sgbm_disparity(s.left, s.narrow_view(), s.right, o);
  const DisparityMetrics narrow = score(narrow_map, s);
  EXPECT_LT(wide.epe, 2.0);
  EXPECT_LT(narrow.epe, 2.0);  // on the wide scale: the narrow pair's disparity times r = 2
  EXPECT_LT(narrow.d1, 15.0);
  EXPECT_EQ(cv::countNonZero(narrow_map <= 0), 0);  // filled
  o.fill = false;
  EXPECT_GT(cv::countNonZero(sgbm_disparity(s.left, s.narrow_view(), s.right, o) <= 0),
            0);  // SGBM leaves holes to fill
}

TEST(Sgbm, BadSettingsAreRefused) {
  const Sample s =
      make_middlebury_dataset(testing::source_path("data/samples/middlebury2001"), "", 2.0)->get(0);
  SgbmOptions o;
  o.num_disparities = 20;
  EXPECT_THROW(sgbm_disparity(s.left, s.narrow_view(), s.right, o), Error);
  EXPECT_THROW(parse_sgbm_pair("both"), Error);
}

}  // namespace
}  // namespace tristereo
