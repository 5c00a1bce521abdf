#include "infer/matcher_agreement.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "slanted_plane.h"

namespace tristereo {
namespace {

TEST(MatcherAgreement, TakesTheMatchersValueOnlyWhereValidAndWithinTheBound) {
  // Per column, network / matcher: 10 / 10.4 (agrees), 0.6 / 0 (a hole, however near),
  // 10 / 11.5 (beyond 1 px), 10 / 9.0 (at it).
  cv::Mat network(2, 4, CV_32F, cv::Scalar(10.0f)), matcher(2, 4, CV_32F);
  for (int y = 0; y < 2; ++y) {
    network.at<float>(y, 1) = 0.6f;
    matcher.at<float>(y, 0) = 10.4f;
    matcher.at<float>(y, 1) = 0.0f;
    matcher.at<float>(y, 2) = 11.5f;
    matcher.at<float>(y, 3) = 9.0f;
  }
  // The bound alone (no trusted pixels).
  const cv::Mat out = take_agreeing(network, matcher, MatcherAgreement{1.0, 0.0});
  for (int y = 0; y < 2; ++y) {
    EXPECT_FLOAT_EQ(out.at<float>(y, 0), 10.4f);
    EXPECT_FLOAT_EQ(out.at<float>(y, 1), 0.6f);
    EXPECT_FLOAT_EQ(out.at<float>(y, 2), 10.0f);
    EXPECT_FLOAT_EQ(out.at<float>(y, 3), 9.0f);
  }
  EXPECT_FLOAT_EQ(take_agreeing(network, matcher, MatcherAgreement{2.0, 0.0}).at<float>(0, 2),
                  11.5f);
  EXPECT_EQ(cv::norm(take_agreeing(network, matcher, MatcherAgreement{0}), network, cv::NORM_INF),
            0);
  EXPECT_EQ(network.at<float>(0, 0), 10.0f);  // the input is left as it is
}

TEST(MatcherAgreement, TrustedPixelsTakeTheMatchersValueWhateverTheNetworks) {
  // Network 10 everywhere; matcher 30 (far from it) at confidences 0.9, 0.5 and 0.2, and a hole
  // of confidence 1.
  const cv::Mat network(1, 4, CV_32F, cv::Scalar(10.0f));
  const cv::Mat matcher = (cv::Mat_<float>(1, 4) << 30, 30, 30, 0);
  const cv::Mat confidence = (cv::Mat_<float>(1, 4) << 0.9f, 0.5f, 0.2f, 1.0f);
  MatcherAgreement a;
  a.trust_confidence = 0.5;
  const cv::Mat out = take_agreeing(network, matcher, a, confidence);
  EXPECT_FLOAT_EQ(out.at<float>(0, 0), 30.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 1), 30.f);  // at the threshold
  EXPECT_FLOAT_EQ(out.at<float>(0, 2), 10.f);  // unsure: the bound decides, and 20 px is beyond
  EXPECT_FLOAT_EQ(out.at<float>(0, 3), 10.f);  // no value, however sure
  a.trust_confidence = 0;
  EXPECT_EQ(cv::norm(take_agreeing(network, matcher, a, confidence), network, cv::NORM_INF), 0);
  // A bound of 0 is the step off, trusted pixels and all.
  EXPECT_EQ(cv::norm(take_agreeing(network, matcher, MatcherAgreement{0, 0.5}, confidence), network,
                     cv::NORM_INF),
            0);
  a.trust_confidence = 1.5;
  EXPECT_THROW(a.validate(), Error);
  a.trust_confidence = std::nan("");
  EXPECT_THROW(a.validate(), Error);
}

TEST(MatcherAgreement, TheMatcherFixesTheFractionAndKeepsTheNetworksGrossErrors) {
  // A slanted plane seen by three views at r = 2; the "network" is the truth biased by 0.45 px,
  // with a block 6 px off that the matcher cannot agree with.
  const int h = 64, w = 160;
  const testing::SlantedPlane plane(h, w, 10, 0.04, 5);
  Sample s;
  s.left = plane.view(0);
  s.middle = plane.view(0.5);
  s.right = plane.view(1);
  cv::Mat network(h, w, CV_32F);
  const cv::Rect gross(40, 20, 30, 20);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      network.at<float>(y, x) =
          static_cast<float>(plane.disparity(x) + (gross.contains({x, y}) ? 6.0 : 0.45));
  // The bound alone: the trusted pixels would take the matcher's value in the block too.
  const cv::Mat out = agree_with_matcher(s, network, 2.0, MatcherAgreement{1.0, 0.0}, 2);
  double before = 0, after = 0;
  int n = 0;
  for (int y = 8; y < h - 8; ++y)
    for (int x = 30; x < w - 8; ++x) {
      if (gross.contains({x, y})) {
        EXPECT_EQ(out.at<float>(y, x), network.at<float>(y, x)) << x << ", " << y;
        continue;
      }
      before += std::abs(network.at<float>(y, x) - plane.disparity(x));
      after += std::abs(out.at<float>(y, x) - plane.disparity(x));
      ++n;
    }
  EXPECT_NEAR(before / n, 0.45, 1e-4);
  EXPECT_LT(after / n, 0.25) << "mean error " << after / n;  // tri-sgm's sub-pixel precision
}

TEST(MatcherAgreement, RangeJustAboveTheNetworksAndTheWidePairForStereoPairs) {
  cv::Mat network(4, 4, CV_32F, cv::Scalar(3.0f));
  network.at<float>(1, 2) = 37.2f;
  Sample s;
  s.left = s.right = s.middle = cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(0));
  TriSgmOptions o = agreement_matcher_options(s, network, 2.5, MatcherAgreement{1.0}, 3);
  EXPECT_EQ(o.maxdisp, 48);  // 37.2 + 1 px of agreement, rounded up to 16
  EXPECT_EQ(o.ratio, 2.5);
  EXPECT_EQ(o.views, TriSgmViews::kBoth);
  EXPECT_EQ(o.threads, 3);
  network.at<float>(1, 2) = 46.5f;  // 46.5 + 1 + the level above it: 49 levels
  EXPECT_EQ(agreement_matcher_options(s, network, 2, MatcherAgreement{1.0}, 1).maxdisp, 64);
  s.binocular = true;
  EXPECT_EQ(agreement_matcher_options(s, network, 1, MatcherAgreement{1.0}, 1).views,
            TriSgmViews::kWide);
}

TEST(MatcherAgreement, BadBoundsAreRefusedByName) {
  for (double bad : {-0.5, 17.0, std::nan("")}) {
    try {
      MatcherAgreement{bad}.validate();
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("matcher agreement"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(MatcherAgreement{0}.validate());
}

}  // namespace
}  // namespace tristereo
