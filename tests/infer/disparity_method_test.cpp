#include "infer/disparity_method.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "core/error.h"
#include "slanted_plane.h"

namespace tristereo {
namespace {

// A plane at 6 + 0.02 x px on the wide scale, ratio 2, with its ground truth.
// A slanted plane seen by an in-line rig of `ratio` (Middle at 1 / ratio of the baseline).
Sample plane_sample(bool binocular, double ratio = 2) {
  const testing::SlantedPlane plane(48, 96, 6.0, 0.02, 5);
  Sample s;
  s.id = "plane";
  s.left = plane.view(0);
  s.right = plane.view(1);
  s.middle = binocular ? s.right : plane.view(1 / ratio);
  s.binocular = binocular;
  s.rig_ratio = ratio;
  s.disparity.value = cv::Mat(s.left.size(), CV_32F);
  for (int x = 0; x < s.left.cols; ++x) {
    s.disparity.value.col(x).setTo(plane.disparity(x));
  }
  s.disparity.valid = cv::Mat(s.left.size(), CV_8U, cv::Scalar(1));
  return s;
}

std::unique_ptr<DisparityMethod> classical(MethodSettings m) {
  return make_disparity_method(m, []() -> std::unique_ptr<DisparityMethod> {
    ADD_FAILURE() << "a classical method built the network";
    return nullptr;
  });
}

TEST(DisparityMethod, RangeIsTheGivenOneRoundedUpOrTheGroundTruthsBaselineRange) {
  const Sample s = plane_sample(false);
  EXPECT_EQ(classical_range(s, 40), 48);
  EXPECT_EQ(classical_range(s, 64, 0.5), 32);
  EXPECT_EQ(classical_range(s, 66, 0.5), 48);
  // The largest true disparity, 6 + 0.02 * 95 = 7.9, by the baseline's rule.
  EXPECT_EQ(classical_range(s, 0), sgbm_num_disparities(7.9));
  Sample no_truth = s;
  no_truth.disparity = DisparityMap{};
  EXPECT_THROW(classical_range(no_truth, 0), Error);
}

TEST(DisparityMethod, SgbmIsOpenCvsOnThePairItNamesOverTheRange) {
  MethodSettings m;
  m.method = MethodKind::kSgbm;
  m.range = 32;
  for (SgbmPair pair : {SgbmPair::kWide, SgbmPair::kNarrow}) {
    m.sgbm_pair = pair;
    const auto method = classical(m);
    EXPECT_EQ(method->name(), std::string("sgbm_") + sgbm_pair_name(pair));
    EXPECT_FALSE(method->has_confidence());
    EXPECT_EQ(method->maxdisp(), 32);
    const Sample s = plane_sample(false);
    SgbmOptions o;
    o.pair = pair;
    o.ratio = 2;
    o.num_disparities = pair == SgbmPair::kNarrow ? 16 : 32;
    PredictTimes t;
    const cv::Mat d = method->predict(s, &t, nullptr);
    EXPECT_EQ(cv::norm(d, sgbm_disparity(s.left, s.middle, s.right, o), cv::NORM_INF), 0);
    EXPECT_GT(t.memory_estimate, 0);
  }
}

TEST(DisparityMethod, TriSgmNamesItsViewsGivesConfidenceAndTakesAPairsWidePair) {
  MethodSettings m;
  m.method = MethodKind::kTriSgm;
  m.range = 32;
  m.tri_sgm.fill = true;
  const Sample triple = plane_sample(false), pair = plane_sample(true);
  for (TriSgmViews v : {TriSgmViews::kBoth, TriSgmViews::kWide, TriSgmViews::kNarrow}) {
    m.tri_sgm.views = v;
    const auto method = classical(m);
    EXPECT_EQ(method->name(), v == TriSgmViews::kBoth
                                  ? "tri_sgm"
                                  : std::string("tri_sgm_") + tri_sgm_views_name(v));
    EXPECT_TRUE(method->has_confidence());
    cv::Mat confidence;
    const cv::Mat d = method->predict(triple, nullptr, &confidence);
    TriSgmOptions o = m.tri_sgm;
    o.maxdisp = 32;
    o.ratio = 2;
    o.threads = 1;
    const TriSgmResult r = tri_sgm(triple.left, triple.middle, triple.right, o);
    EXPECT_EQ(cv::norm(d, r.disparity, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(confidence, r.confidence, cv::NORM_INF), 0);
  }
  // On a pair, every view setting is the wide pair's matching.
  m.tri_sgm.views = TriSgmViews::kBoth;
  const cv::Mat both = classical(m)->predict(pair, nullptr, nullptr);
  m.tri_sgm.views = TriSgmViews::kWide;
  EXPECT_EQ(cv::norm(both, classical(m)->predict(pair, nullptr, nullptr), cv::NORM_INF), 0);
  // On the plane it is right within a pixel away from the left border.
  const cv::Rect inner(40, 8, 48, 32);
  EXPECT_LT(cv::norm(both(inner), pair.disparity.value(inner), cv::NORM_INF), 1.0);
}

TEST(DisparityMethod, RefusesARangeAsWideAsTheImageAndNamesABadSetting) {
  MethodSettings m;
  m.method = MethodKind::kSgbm;
  m.range = 96;
  try {
    classical(m)->predict(plane_sample(false), nullptr, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("96 px of disparity, but the images are 96 px wide"),
              std::string::npos)
        << e.what();
  }
  m.range = 32;
  m.max_memory_mb = 1;  // below any estimate
  EXPECT_THROW(classical(m)->predict(plane_sample(false), nullptr, nullptr), Error);
  try {
    parse_method("census");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'census'"), std::string::npos) << e.what();
  }
  m.method = MethodKind::kSgbm;
  m.range = -1;
  EXPECT_THROW(classical(m), Error);
  m.range = 32;
  Sample far_top = plane_sample(false);
  far_top.rig_ratio = 0.05;  // below 1 is an L-shaped rig's Top farther than Right, down to 1/16
  try {
    classical(m)->predict(far_top, nullptr, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("plane: the rig's ratio must be in [1/16, 16], got 0.05"),
              std::string::npos)
        << e.what();
  }
}

// An L-shaped rig's estimate counts its two pairs' whole-shift costs (a byte per pixel and shift).
TEST(DisparityMethod, AnLShapedRigsEstimateCountsItsPairsShiftCosts) {
  MethodSettings m;
  m.method = MethodKind::kTriSgm;
  const double in_line = m.peak_bytes(1e6, 128),
               l_shaped = m.peak_bytes(1e6, 128, RigLayout::kLShaped);
  EXPECT_NEAR(l_shaped - in_line, 1e6 * ((128 + 3) + (64 + 3)), 1);
}

TEST(DisparityMethod, ASeededRangeCoversThePreviousFramesDisparitiesWithAMargin) {
  cv::Mat d(50, 40, CV_32F);
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x) d.at<float>(y, x) = static_cast<float>(x + 1);  // 1..40
  }
  EXPECT_EQ(seeded_range(d, 128), 64);  // 1.2 * 40 + 8 = 56
  d.at<float>(0, 0) = 120;              // one outlier in 2,000: beyond the 99.5th percentile
  EXPECT_EQ(seeded_range(d, 128), 64);
  EXPECT_EQ(seeded_range(cv::Mat::zeros(8, 8, CV_32F), 128), 128);  // nothing known: all of it
  EXPECT_EQ(seeded_range(cv::Mat(8, 8, CV_32F, cv::Scalar(5)), 128), 32);     // at least 32
  EXPECT_EQ(seeded_range(cv::Mat(8, 8, CV_32F, cv::Scalar(127)), 128), 128);  // at most all
  EXPECT_EQ(seeded_range(cv::Mat(8, 8, CV_32F, cv::Scalar(100)), 256), 128);  // widened: 128
}

// A seeded stream's first frame searches the whole range, the next ones what the previous
// frame needed (the plane's 6-8 px: 32), as an unseeded method over that range would; the
// method itself keeps nothing.
TEST(DisparityMethod, ASeededStreamSearchesThePreviousFramesRangeAfterItsFirst) {
  const Sample s = plane_sample(false);
  for (const char* name : {"tri-sgm", "sgbm"}) {
    MethodSettings m;
    m.method = parse_method(name);
    m.range = 64;
    const auto method = classical(m);
    const cv::Mat whole = method->predict(s, nullptr, nullptr);
    m.range = 32;
    const cv::Mat narrow = classical(m)->predict(s, nullptr, nullptr);
    ASSERT_GT(cv::norm(whole, narrow, cv::NORM_INF), 0) << name << ": the ranges give the same";
    StreamRangeSeed seed;
    for (const cv::Mat* expected : {&whole, &narrow, &narrow}) {
      Sample frame = s;
      seed.limit(frame);
      EXPECT_EQ(frame.search_limit, expected == &whole ? 0 : 32) << name;
      const cv::Mat d = method->predict(frame, nullptr, nullptr);
      EXPECT_EQ(cv::norm(d, *expected, cv::NORM_INF), 0) << name;
      seed.remember(d);
    }
    EXPECT_EQ(cv::norm(method->predict(s, nullptr, nullptr), whole, cv::NORM_INF), 0) << name;
    EXPECT_EQ(method->maxdisp(), 64);  // what its colour maps and scores span
  }
}

// One method object shared by threads whose samples come from rigs of different ratios: each
// gets what it gets alone.
TEST(DisparityMethod, ThreadsOfDifferentRigsShareOneMethod) {
  std::vector<Sample> samples;
  for (double ratio : {2.0, 3.0, 4.0, 1.5}) samples.push_back(plane_sample(false, ratio));
  for (const char* name : {"tri-sgm", "sgbm"}) {
    MethodSettings m;
    m.method = parse_method(name);
    m.range = 32;
    const auto method = classical(m);
    std::vector<cv::Mat> alone, together(samples.size());
    for (const Sample& s : samples) alone.push_back(method->predict(s, nullptr, nullptr));
    Sample misread = samples[1];
    misread.rig_ratio = 2;  // the ratio matters, so that the test can fail
    ASSERT_GT(cv::norm(method->predict(misread, nullptr, nullptr), alone[1], cv::NORM_INF), 0)
        << name;
    std::vector<std::thread> threads;
    for (size_t i = 0; i < samples.size(); ++i) {
      threads.emplace_back([&, i] {
        for (int k = 0; k < 3; ++k) together[i] = method->predict(samples[i], nullptr, nullptr);
      });
    }
    for (std::thread& t : threads) t.join();
    for (size_t i = 0; i < samples.size(); ++i) {
      EXPECT_EQ(cv::norm(together[i], alone[i], cv::NORM_INF), 0) << name << " " << i;
    }
  }
}

}  // namespace
}  // namespace tristereo
