#include "run/frame_prediction.h"

#include <gtest/gtest.h>

#include "fake_method.h"
#include "test_util.h"

namespace tristereo {
namespace {

using testing::FakeMethod;
using testing::grey_sample;

RigGeometry rig_of_ratio(double ratio, int width = 0) {
  RigGeometry rig;
  rig.focal_px = 100;
  rig.baseline_lr = 0.3;
  rig.baseline_lm = 0.3 / ratio;
  rig.cx = 4;
  rig.cy = 4;
  rig.width = width;
  rig.height = width > 0 ? 8 : 0;
  return rig;
}

TEST(FramePrediction, TheRigsRatioElseTheGivenOneTravelsWithTheSample) {
  FakeMethod method;
  Sample s = grey_sample("a");
  const RigGeometry rig = rig_of_ratio(3);
  predict_frame(method, s, &rig, "rig.json", 5, 0);
  predict_frame(method, s, nullptr, "", 5, 0);
  predict_frame(method, s, nullptr, "", 0, 0);
  EXPECT_EQ(method.ratios, (std::vector<double>{3, 5, 0}));
}

TEST(FramePrediction, PixelsBelowTheConfidenceCutBecomeUnknown) {
  FakeMethod method;
  Sample s = grey_sample("a", 40);
  const FramePrediction all = predict_frame(method, s, nullptr, "", 0, 0);
  const FramePrediction cut = predict_frame(method, s, nullptr, "", 0, 0.5);
  for (int x = 0; x < 40; ++x) {
    const float kept = all.disparity.at<float>(0, x);
    EXPECT_FLOAT_EQ(kept, 10 + x / 10.0f);
    EXPECT_FLOAT_EQ(cut.disparity.at<float>(3, x), x / 40.0 < 0.5 ? 0.0f : kept) << x;
  }
  FakeMethod no_confidence(false);
  EXPECT_NE(testing::thrown_message([&] {
              predict_frame(no_confidence, s, nullptr, "", 0, 0.5);
            }).find("--min-confidence needs a method with a confidence"),
            std::string::npos);
}

TEST(FramePrediction, ARigOfAnotherImageSizeIsRefusedByName) {
  FakeMethod method;
  Sample s = grey_sample("a", 40);
  const RigGeometry rig = rig_of_ratio(2, 64);
  const std::string m =
      testing::thrown_message([&] { predict_frame(method, s, &rig, "cams/rig.json", 0, 0); });
  EXPECT_NE(m.find("cams/rig.json"), std::string::npos) << m;
  EXPECT_TRUE(method.ratios.empty());
}

TEST(FramePrediction, AStreamsSeedLimitsTheNextFramesSearch) {
  FakeMethod method;  // disparities 10 .. 13.9 px
  StreamRangeSeed seed;
  Sample first = grey_sample("0"), second = grey_sample("1");
  predict_frame(method, first, nullptr, "", 0, 0, &seed);
  predict_frame(method, second, nullptr, "", 0, 0, &seed);
  ASSERT_EQ(method.limits.size(), 2u);
  cv::Mat previous(8, 40, CV_32F);
  for (int x = 0; x < 40; ++x) previous.col(x).setTo(10 + x / 10.0f);
  EXPECT_EQ(method.limits[1], seeded_range(previous, 1 << 20));
  EXPECT_LT(method.limits[1], 64);
  EXPECT_NE(method.limits[0], method.limits[1]);
}

}  // namespace
}  // namespace tristereo
