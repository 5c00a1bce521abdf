#include "metrics/disparity_metrics.h"

#include <gtest/gtest.h>

namespace tristereo {
namespace {

TEST(DisparityMetrics, HandMadeMapWithKnownAnswers) {
  // gt:   10   50   100  150  (maxdisp 192: far < 64 <= middle < 128 <= near)
  // pred: 10.5 54   100  0    (errors 0.5, 4, 0, 150); a fifth pixel without ground truth.
  const auto gt = torch::tensor({10.f, 50.f, 100.f, 150.f, 0.f}).view({1, 5});
  const auto pred = torch::tensor({10.5f, 54.f, 100.f, 0.f, 7.f}).view({1, 5});
  const auto valid = torch::tensor({true, true, true, true, false}).view({1, 5});
  const MetricBreakdown b = measure_disparity(pred, gt, valid, 192);
  const DisparityMetrics m = finalize(b.all);
  EXPECT_EQ(m.pixels, 4);
  EXPECT_DOUBLE_EQ(m.epe, (0.5 + 4 + 0 + 150) / 4);
  // D1: |e| > 3 and > 5 %: 4 px at 50 (8 %) yes; 150 yes -> 2 of 4.
  EXPECT_DOUBLE_EQ(m.d1, 50.0);
  EXPECT_DOUBLE_EQ(m.px1, 50.0);                          // 4 and 150
  EXPECT_NEAR(m.mre, (0.05 + 0.08 + 0 + 1.0) / 4, 1e-9);  // a fraction
  EXPECT_DOUBLE_EQ(m.pxre1, 25.0);  // only 150 px at 150 (relative error 1) is >= 1
  EXPECT_EQ(finalize(b.ranges[kFar]).pixels, 2);
  EXPECT_EQ(finalize(b.ranges[kMiddle]).pixels, 1);
  EXPECT_EQ(finalize(b.ranges[kNear]).pixels, 1);
  EXPECT_DOUBLE_EQ(finalize(b.ranges[kNear]).epe, 150.0);
  EXPECT_DOUBLE_EQ(finalize(b.ranges[kFar]).d1, 50.0);
}

TEST(DisparityMetrics, BadTwoAndGrossErrorsCountWhatTheirNamesSay) {
  // Errors 2 (not beyond 2), 2.5, 20 (not beyond 20), 20.5 and 0.
  const auto gt = torch::tensor({30.f, 30.f, 30.f, 30.f, 30.f}).view({1, 5});
  const auto pred = torch::tensor({32.f, 27.5f, 50.f, 9.5f, 30.f}).view({1, 5});
  MetricBreakdown b = measure_disparity(pred, gt, torch::ones({1, 5}, torch::kBool), 192);
  EXPECT_DOUBLE_EQ(finalize(b.all).bad2, 60.0);
  EXPECT_DOUBLE_EQ(finalize(b.all).gross, 20.0);
  b.add(b);
  EXPECT_EQ(b.all.bad2_outliers, 6);
  EXPECT_EQ(b.all.gross_outliers, 2);
}

TEST(DisparityMetrics, ExcludesOutOfRangeGroundTruthAndAddsUp) {
  const auto gt = torch::tensor({200.f, 20.f}).view({1, 2});
  const auto pred = torch::tensor({0.f, 21.f}).view({1, 2});
  const auto valid = torch::ones({1, 2}, torch::kBool);
  MetricBreakdown b = measure_disparity(pred, gt, valid, 192);
  EXPECT_EQ(b.all.pixels, 1);  // 200 >= maxdisp
  b.add(measure_disparity(pred, gt, valid, 192));
  EXPECT_EQ(b.all.pixels, 2);
  EXPECT_DOUBLE_EQ(finalize(b.all).epe, 1.0);
  EXPECT_EQ(finalize(MetricSums{}).pixels, 0);
}

}  // namespace
}  // namespace tristereo
