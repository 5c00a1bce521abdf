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
  // The bound alone (no trusted pixels), holes the network's.
  const MatcherHoles holes = MatcherHoles::kNetwork;
  const cv::Mat out = take_agreeing(network, matcher, MatcherAgreement{1.0, 0.0, holes, 0});
  for (int y = 0; y < 2; ++y) {
    EXPECT_FLOAT_EQ(out.at<float>(y, 0), 10.4f);
    EXPECT_FLOAT_EQ(out.at<float>(y, 1), 0.6f);
    EXPECT_FLOAT_EQ(out.at<float>(y, 2), 10.0f);
    EXPECT_FLOAT_EQ(out.at<float>(y, 3), 9.0f);
  }
  EXPECT_FLOAT_EQ(
      take_agreeing(network, matcher, MatcherAgreement{2.0, 0.0, holes, 0}).at<float>(0, 2), 11.5f);
  EXPECT_EQ(cv::norm(take_agreeing(network, matcher, MatcherAgreement{0}), network, cv::NORM_INF),
            0);
  EXPECT_EQ(network.at<float>(0, 0), 10.0f);  // the input is left as it is
}

// Holes row by row (matcher 0 = a hole; the network's value in brackets where it matters):
//   occlusion: 5 [18] [19] 20
//   span:      8 [6.5] [30] 5
//   start:     [3] [9.5] 9 9
//   no value:  all holes
struct HoleRows {
  cv::Mat network = (cv::Mat_<float>(4, 4) << 5, 18, 19, 20,  //
                     8, 6.5f, 30, 5,                          //
                     3, 9.5f, 9, 9,                           //
                     1, 2, 3, 4);
  cv::Mat matcher = (cv::Mat_<float>(4, 4) << 5, 0, 0, 20,  //
                     8, 0, 0, 5,                            //
                     0, 0, 9, 9,                            //
                     0, 0, 0, 0);
  // Only the holes' rule: no trusted pixels, no veto.
  static MatcherAgreement agreement(MatcherHoles holes) {
    MatcherAgreement a;
    a.trust_confidence = 0;
    a.veto_difference = 0;
    a.holes = holes;
    return a;
  }
};

// kBounded: the occlusion 5, 5 (a nearer surface to its right: the background); the span 6.5
// (inside [5 - 1, 8 + 1]), 8 (outside: the left neighbour); the start 9, 9 (out of the Right
// view: filled); no value: the network's.
TEST(MatcherAgreement,
     BoundedHolesKeepTheNetworkBetweenTheirNeighboursAndTheBackgroundInOcclusions) {
  const HoleRows rows;
  const cv::Mat want = (cv::Mat_<float>(4, 4) << 5, 5, 5, 20,  //
                        8, 6.5f, 8, 5,                         //
                        9, 9, 9, 9,                            //
                        1, 2, 3, 4);
  MatcherAgreement a = HoleRows::agreement(MatcherHoles::kBounded);
  EXPECT_EQ(cv::norm(take_agreeing(rows.network, rows.matcher, a), want, cv::NORM_INF), 0);
  // The step off leaves the holes alone too.
  a.max_difference = 0;
  EXPECT_EQ(cv::norm(take_agreeing(rows.network, rows.matcher, a), rows.network, cv::NORM_INF), 0);
  EXPECT_EQ(parse_matcher_holes(matcher_holes_name(MatcherHoles::kNetwork)),
            MatcherHoles::kNetwork);
  EXPECT_EQ(parse_matcher_holes("bounded"), MatcherHoles::kBounded);
  EXPECT_EQ(parse_matcher_holes("background"), MatcherHoles::kBackground);
  EXPECT_THROW(parse_matcher_holes("fill"), Error);
}

// kBackground (the default): every hole the farther of its two neighbours (the span 5, 5), a
// row's start its one neighbour, a row without kept values the network's.
TEST(MatcherAgreement, BackgroundHolesTakeTheFartherNeighbourAsEveryMethodFillsThem) {
  const HoleRows rows;
  const cv::Mat want = (cv::Mat_<float>(4, 4) << 5, 5, 5, 20,  //
                        8, 5, 5, 5,                            //
                        9, 9, 9, 9,                            //
                        1, 2, 3, 4);
  EXPECT_EQ(MatcherAgreement{}.holes, MatcherHoles::kBackground);
  EXPECT_EQ(cv::norm(take_agreeing(rows.network, rows.matcher,
                                   HoleRows::agreement(MatcherHoles::kBackground)),
                     want, cv::NORM_INF),
            0);
}

// The veto: tri-sgm's value 30 against the network's 10 at (tri-sgm's confidence, the network's)
// = (0.2, 0.9) vetoed, (0.6, 0.9) tri-sgm sure, (0.2, 0.3) the network unsure; 10.5, within
// 12 px of the network, at (0.2, 0.9) kept. A vetoed pixel is a hole: the background of its
// neighbours, 4 and 30.
TEST(MatcherAgreement, TheSureNetworkVetoesTheUnsureMatchersFarValuesIntoHoles) {
  const cv::Mat network = (cv::Mat_<float>(1, 6) << 4, 10, 10, 10, 10, 8);
  const cv::Mat matcher = (cv::Mat_<float>(1, 6) << 4, 30, 30, 30, 10.5f, 8);
  const cv::Mat confidence = (cv::Mat_<float>(1, 6) << 0.9f, 0.2f, 0.6f, 0.2f, 0.2f, 0.9f);
  const cv::Mat network_confidence = (cv::Mat_<float>(1, 6) << 0.9f, 0.9f, 0.9f, 0.3f, 0.9f, 0.9f);
  MatcherAgreement a;  // the default: a veto beyond 12 px at confidence 0.5
  const cv::Mat out = take_agreeing(network, matcher, a, confidence, network_confidence);
  const cv::Mat want = (cv::Mat_<float>(1, 6) << 4, 4, 30, 30, 10.5f, 8);
  EXPECT_EQ(cv::norm(out, want, cv::NORM_INF), 0) << out;
  // Without the network's confidence the veto cannot run, and says so.
  EXPECT_THROW(take_agreeing(network, matcher, a, confidence), Error);
  // Off: tri-sgm's trusted values stand.
  a.veto_difference = 0;
  const cv::Mat kept = (cv::Mat_<float>(1, 6) << 4, 30, 30, 30, 10.5f, 8);
  EXPECT_EQ(cv::norm(take_agreeing(network, matcher, a, confidence), kept, cv::NORM_INF), 0);
  a.veto_difference = -1;
  EXPECT_THROW(a.validate(), Error);
  a.veto_difference = 12;
  a.veto_confidence = 0;
  EXPECT_THROW(a.validate(), Error);
}

TEST(MatcherAgreement, TrustedPixelsTakeTheMatchersValueWhateverTheNetworks) {
  // Network 10 everywhere; matcher 30 (far from it) at confidences 0.9, 0.5 and 0.2, and a hole
  // of confidence 1.
  const cv::Mat network(1, 4, CV_32F, cv::Scalar(10.0f));
  const cv::Mat matcher = (cv::Mat_<float>(1, 4) << 30, 30, 30, 0);
  const cv::Mat confidence = (cv::Mat_<float>(1, 4) << 0.9f, 0.5f, 0.2f, 1.0f);
  MatcherAgreement a;
  a.trust_confidence = 0.5;
  a.holes = MatcherHoles::kNetwork;
  a.veto_difference = 0;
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
  // The bound alone: the trusted pixels would take the matcher's value in the block too; its
  // holes the network's.
  const cv::Mat out = agree_with_matcher(s, network, 32, 2.0,
                                         MatcherAgreement{1.0, 0.0, MatcherHoles::kNetwork, 0}, 2);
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

TEST(MatcherAgreement, TheNetworksRangeBelowTheWidthAndTheWidePairForStereoPairs) {
  Sample s;
  s.left = s.right = s.middle = cv::Mat(4, 200, CV_8UC3, cv::Scalar::all(0));
  TriSgmOptions o = agreement_matcher_options(s, 128, 2.5, 3);
  EXPECT_EQ(o.maxdisp, 128);
  EXPECT_EQ(o.ratio, 2.5);
  EXPECT_EQ(o.views, TriSgmViews::kBoth);
  EXPECT_EQ(o.threads, 3);
  EXPECT_EQ(agreement_matcher_options(s, 100, 2, 1).maxdisp, 112);  // rounded up to 16
  EXPECT_EQ(agreement_matcher_options(s, 256, 2, 1).maxdisp, 192);  // below the 200 px width
  s.binocular = true;
  EXPECT_EQ(agreement_matcher_options(s, 128, 1, 1).views, TriSgmViews::kWide);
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
