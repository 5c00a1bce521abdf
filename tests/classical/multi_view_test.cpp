#include "classical/multi_view.h"

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "random_grey.h"
#include "slanted_plane.h"
#include "test_util.h"

namespace tristereo {
namespace {

using testing::random_grey;

// A smooth random texture, so that census and the gradient term both see structure.
cv::Mat texture(int h, int w, int seed) {
  cv::Mat out;
  cv::GaussianBlur(random_grey(h, w, seed), out, cv::Size(5, 5), 1.0);
  cv::normalize(out, out, 0, 255, cv::NORM_MINMAX);
  return out;
}

// A network of random weights, 1 -> 8 -> 8 channels.
std::shared_ptr<const CostNetwork> random_network() {
  cv::RNG rng(5);
  CostNetwork n;
  for (int inputs : {1, 8}) {
    CostNetwork::Layer l{cv::Mat(8, inputs * 9, CV_32F), cv::Mat(1, 8, CV_32F)};
    rng.fill(l.weight, cv::RNG::NORMAL, 0, 1.0 / std::sqrt(inputs * 9.0));
    rng.fill(l.bias, cv::RNG::NORMAL, 0, 0.1);
    n.layers.push_back(l);
  }
  return std::make_shared<const CostNetwork>(n);
}

bool equal_volumes(const Volume<uint8_t>& a, const Volume<uint8_t>& b) {
  return a.height == b.height && a.width == b.width && a.depth == b.depth &&
         std::equal(a.data.begin(), a.data.end(), b.data.begin());
}

// The volume with x mirrored.
Volume<uint8_t> mirrored(const Volume<uint8_t>& v) {
  Volume<uint8_t> out(v.height, v.width, v.depth);
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x)
      std::copy(v.at(y, x), v.at(y, x) + v.depth, out.at(y, v.width - 1 - x));
  return out;
}

cv::Mat flipped(const cv::Mat& m) {
  cv::Mat out;
  cv::flip(m, out, 1);
  return out;
}

TEST(MultiView, TheRuleOfTwoViewsIsTriSgmsAndOneViewIsTwiceItsCost) {
  for (const int penalty : {0, 8, 30})
    for (int a = -1; a < 64; ++a)
      for (int b = -1; b < 64; ++b) {
        const int ca = a < 0 ? 1000 : a, cb = b < 0 ? 1000 : b;
        ASSERT_EQ(combine_view_costs({ca, cb}, penalty),
                  combine_pair_costs(a, b, TriSgmViews::kBoth, penalty))
            << a << " " << b << " " << penalty;
        ASSERT_EQ(combine_view_costs({ca}, penalty),
                  combine_pair_costs(a, b, TriSgmViews::kWide, penalty));
      }
}

TEST(MultiView, TheRuleKeepsTheBestViewsAndChargesTheViewsLeftOut) {
  // Four views, one occluded: the best two (mean 11, times 2) and two left out (2 * 2 * 8 / 4).
  EXPECT_EQ(combine_view_costs({40, 10, 1000, 12}, 8), 22 + 8);
  // All agree: all kept, no charge.
  EXPECT_EQ(combine_view_costs({10, 10, 10, 10}, 8), 20);
  // Three views: at least two kept; the best two beat all three plus nothing left out.
  EXPECT_EQ(combine_view_costs({5, 7, 60}, 6), std::min(2 * 12 / 2 + 4, (4 * 72 + 3) / 6));
  // One view alone where the others do not see the pixel (all on one side of an edge): 2 * 4
  // and three left out (2 * 3 * 8 / 4).
  EXPECT_EQ(combine_view_costs({50, 4, 1000, 60}, 8), 8 + 12);
  // Every view outside: the cap.
  EXPECT_EQ(combine_view_costs({1000, 1000, 1000}, 8), 126);
}

// The in-line triple as views (R at share 1, M at 1 / r) is tri-sgm's cost cell for cell, for
// census with both Birchfield-Tomasi terms and for the learned cost with census beside it; one
// view is the pair's cost.
TEST(MultiView, AnInlineTripleIsTriSgmsCostExactly) {
  const cv::Mat l = texture(24, 90, 1), m = texture(24, 90, 2), r = texture(24, 90, 3);
  for (const bool learned : {false, true})
    for (const double ratio : {2.0, 3.0}) {
      TriSgmOptions o;
      o.maxdisp = 30;
      o.ratio = ratio;
      o.intensity_weight = 1.5;
      if (learned) {
        o.cost = TriSgmCost::kLearned;
        o.cost_network = random_network();
      }
      const std::vector<MatchedView> triple = {{r, ViewAxis::kHorizontal, 1.0},
                                               {m, ViewAxis::kHorizontal, 1.0 / ratio}};
      EXPECT_TRUE(equal_volumes(multi_view_cost(l, triple, o), tri_sgm_cost({l, m, r}, o)))
          << learned << " " << ratio;
      o.views = TriSgmViews::kWide;
      EXPECT_TRUE(equal_volumes(multi_view_cost(l, {triple[0]}, o), tri_sgm_cost({l, {}, r}, o)))
          << learned << " " << ratio;
    }
}

// Each view's cost alone (twice its pair cost) gives the views' cost by the rule, for two to
// five views, wherever every view's pixel lies inside its image.
TEST(MultiView, TheCostOfSeveralViewsIsTheRuleOverEachViewsCost) {
  const int h = 12, w = 60, dn = 16;
  const cv::Mat l = texture(h, w, 11);
  std::vector<MatchedView> all;
  const double shares[] = {0.25, 1.0, -0.5, 0.75, -1.0};
  for (int i = 0; i < 5; ++i)
    all.push_back({texture(h, w, 12 + i), ViewAxis::kHorizontal, shares[i]});
  TriSgmOptions o;
  o.maxdisp = dn;
  std::vector<Volume<uint8_t>> alone;
  for (const MatchedView& v : all) alone.push_back(multi_view_cost(l, {v}, o));
  for (int m = 2; m <= 5; ++m) {
    const std::vector<MatchedView> views(all.begin(), all.begin() + m);
    const Volume<uint8_t> cost = multi_view_cost(l, views, o);
    for (int y = 0; y < h; ++y)
      for (int x = dn + 1; x < w - dn - 1; ++x)
        for (int d = 0; d < dn; ++d) {
          std::vector<int> costs;
          for (int i = 0; i < m; ++i) costs.push_back(alone[i].at(y, x)[d] / 2);
          ASSERT_EQ(cost.at(y, x)[d], combine_view_costs(costs, o.occlusion_penalty))
              << m << " views, y " << y << " x " << x << " d " << d;
        }
  }
}

// Views on both axes: each axis's views by the rule, the two axes averaged; the cap where either
// axis's views all leave their images; the horizontal axis alone at a pixel where the vertical
// views do not see the horizontal ones' best disparity.
TEST(MultiView, ViewsOnBothAxesAreCombinedAxisByAxis) {
  EXPECT_EQ(combine_axis_costs({20, 30}, {31, 40}), (std::vector<int>{26, 35}));
  EXPECT_EQ(combine_axis_costs({-1, 30}, {31, 40}), (std::vector<int>{126, 35}));
  EXPECT_EQ(combine_axis_costs({20, 30}, {31, -1}), (std::vector<int>{26, 126}));
  EXPECT_EQ(combine_axis_costs({30, 20}, {31, -1}), (std::vector<int>{30, 20}));  // blind at best
  EXPECT_EQ(combine_axis_costs({20, -1}, {31, -1}), (std::vector<int>{26, 126}));
  EXPECT_EQ(combine_axis_costs({-1, -1}, {-1, -1}), (std::vector<int>{126, 126}));
  const int h = 40, w = 40, dn = 12;
  const cv::Mat l = texture(h, w, 21);
  // Vertical views above and below (every pixel seen along its column at every d), then one
  // below alone (the last rows blind at the largest d).
  for (const std::vector<MatchedView>& views :
       std::vector<std::vector<MatchedView>>{{{texture(h, w, 22), ViewAxis::kVertical, -0.5},
                                              {texture(h, w, 23), ViewAxis::kHorizontal, 1.0},
                                              {texture(h, w, 24), ViewAxis::kVertical, 0.75},
                                              {texture(h, w, 25), ViewAxis::kHorizontal, 0.5}},
                                             {{texture(h, w, 23), ViewAxis::kHorizontal, 1.0},
                                              {texture(h, w, 24), ViewAxis::kVertical, -0.75}}}) {
    TriSgmOptions o;
    o.maxdisp = dn;
    std::vector<Volume<uint8_t>> alone;
    for (const MatchedView& v : views) alone.push_back(multi_view_cost(l, {v}, o));
    const Volume<uint8_t> cost = multi_view_cost(l, views, o);
    // Square images, whose transpose OpenCV writes in place where it can: the inputs stay.
    EXPECT_EQ(cv::norm(l, texture(h, w, 21), cv::NORM_INF), 0);
    int blind_pixels = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        // A view sees the pixel at d where its shifted pixel stays in the image (the shares are
        // quarters: the shifts exact).
        const auto inside = [&](const MatchedView& v, int d) {
          const double p = (v.axis == ViewAxis::kHorizontal ? x : y) - v.share * d;
          return p >= 0 && p <= (v.axis == ViewAxis::kHorizontal ? w : h) - 1;
        };
        std::vector<int> axis_cost[2];
        for (const ViewAxis a : {ViewAxis::kHorizontal, ViewAxis::kVertical}) {
          for (int d = 0; d < dn; ++d) {
            std::vector<int> costs;
            bool seen = false;
            for (size_t i = 0; i < views.size(); ++i) {
              if (views[i].axis != a) continue;
              seen = seen || inside(views[i], d);
              costs.push_back(inside(views[i], d) ? alone[i].at(y, x)[d] / 2 : 1000);
            }
            axis_cost[a == ViewAxis::kVertical].push_back(
                seen ? combine_view_costs(costs, o.occlusion_penalty) : -1);
          }
        }
        const std::vector<int> expected = combine_axis_costs(axis_cost[0], axis_cost[1]);
        for (int d = 0; d < dn; ++d) {  // where the horizontal axis stands alone
          if (axis_cost[1][d] < 0 && expected[d] < 126) {
            ++blind_pixels;
            break;
          }
        }
        for (int d = 0; d < dn; ++d) {
          ASSERT_EQ(cost.at(y, x)[d], expected[d]) << "y " << y << " x " << x << " d " << d;
        }
      }
    EXPECT_EQ(blind_pixels > 0, views.size() == 2) << "both rules ran";
  }
}

// A view left of the reference is the mirrored problem's view on its right.
TEST(MultiView, AViewOnTheLeftIsTheMirroredViewOnTheRight) {
  const cv::Mat l = texture(20, 70, 4), v = texture(20, 70, 5), m = texture(20, 70, 6);
  TriSgmOptions o;
  o.maxdisp = 24;
  const Volume<uint8_t> left_of =
      multi_view_cost(l, {{v, ViewAxis::kHorizontal, -0.75}, {m, ViewAxis::kHorizontal, 0.5}}, o);
  const Volume<uint8_t> right_of = multi_view_cost(
      flipped(l),
      {{flipped(v), ViewAxis::kHorizontal, 0.75}, {flipped(m), ViewAxis::kHorizontal, -0.5}}, o);
  EXPECT_TRUE(equal_volumes(left_of, mirrored(right_of)));
}

TEST(MultiView, TheWholeMatcherOnAnInlineTripleIsTriSgm) {
  const testing::SlantedPlane plane(48, 120, 8, 0.05, 3);
  TriSgmOptions o;
  o.maxdisp = 32;
  const TriSgmResult a = tri_sgm(plane.view(0), plane.view(0.5), plane.view(1), o);
  const TriSgmResult b = multi_view_sgm(
      plane.view(0),
      {{plane.view(1), ViewAxis::kHorizontal, 1.0}, {plane.view(0.5), ViewAxis::kHorizontal, 0.5}},
      o);
  EXPECT_EQ(cv::norm(a.disparity, b.disparity, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.confidence, b.confidence, cv::NORM_INF), 0);
}

// Mean absolute error against the plane's truth inside a margin, and the share of pixels with
// a disparity there.
struct PlaneError {
  double epe, coverage;
};
PlaneError plane_error(const cv::Mat& disparity, const testing::SlantedPlane& plane, int margin,
                       bool transposed) {
  double sum = 0;
  int n = 0, total = 0;
  for (int y = margin; y < disparity.rows - margin; ++y)
    for (int x = margin; x < disparity.cols - margin; ++x) {
      ++total;
      const float d = disparity.at<float>(y, x);
      if (d <= 0) continue;
      sum += std::abs(d - plane.disparity(transposed ? y : x));
      ++n;
    }
  return {n > 0 ? sum / n : 1e9, double(n) / total};
}

// A camera above the reference (image y grows downwards: a negative vertical share) and one
// below, matched along columns; the truth by construction on a plane slanted along y.
TEST(MultiView, VerticalViewsAreMatchedAlongColumns) {
  const testing::SlantedPlane plane(100, 48, 8, 0.05, 7);  // rows and columns swapped below
  const auto top = [&](double share) { return cv::Mat(plane.view(share).t()); };
  TriSgmOptions o;
  o.maxdisp = 32;
  o.speckle_window = 0;
  const TriSgmResult above = multi_view_sgm(top(0), {{top(-1), ViewAxis::kVertical, -1.0}}, o);
  const TriSgmResult both = multi_view_sgm(
      top(0), {{top(-1), ViewAxis::kVertical, -1.0}, {top(0.5), ViewAxis::kVertical, 0.5}}, o);
  for (const TriSgmResult* r : {&above, &both}) {
    const PlaneError e = plane_error(r->disparity, plane, 10, /*transposed=*/true);
    EXPECT_LT(e.epe, 0.3);
    EXPECT_GT(e.coverage, 0.8);
  }
}

// Horizontal stripes (texture along y only, sensor noise along x): the horizontal pair has
// nothing to match, the vertical pair of an L-shaped rig finds the plane; the rig of both
// keeps the vertical pair's answer.
TEST(MultiView, AnLShapedRigSeesHorizontalStripesThatAnInlineRigCannot) {
  const int h = 64, w = 96;
  const double truth = 12;  // on the L-R scale; Top at half the baseline, above Left
  cv::Mat stripes(h + 40, 1, CV_32F);
  cv::RNG(9).fill(stripes, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::resize(stripes, stripes, cv::Size(w + 40, h + 40), 0, 0, cv::INTER_NEAREST);
  cv::GaussianBlur(stripes, stripes, cv::Size(1, 5), 0, 1.0);
  const auto view = [&](double dx, double dy, int seed) {
    // The view sees Left's (x, y) at (x - dx, y - dy): a window of the stripes, plus noise.
    cv::Mat v = stripes(cv::Rect(20 + static_cast<int>(dx), 20 + static_cast<int>(dy), w, h))
                    .clone(),
            noise(h, w, CV_32F);
    cv::RNG(seed).fill(noise, cv::RNG::NORMAL, 0.0, 0.01);
    v = cv::min(cv::max(v + noise, 0.0), 1.0);
    cv::Mat rgb;
    cv::cvtColor(v, rgb, cv::COLOR_GRAY2RGB);
    return rgb;
  };
  const cv::Mat left = view(0, 0, 1), right = view(truth, 0, 2), top = view(0, -truth / 2, 3);
  TriSgmOptions o;
  o.maxdisp = 32;
  o.speckle_window = 0;
  const auto error = [&](const std::vector<MatchedView>& views) {
    const cv::Mat d = multi_view_sgm(left, views, o).disparity;
    int good = 0, total = 0;
    for (int y = 12; y < h - 12; ++y)
      for (int x = 16; x < w - 16; ++x) {
        ++total;
        good += std::abs(d.at<float>(y, x) - truth) < 1.0;
      }
    return double(good) / total;
  };
  const double inline_pair = error({{right, ViewAxis::kHorizontal, 1.0}});
  const double l_shaped =
      error({{right, ViewAxis::kHorizontal, 1.0}, {top, ViewAxis::kVertical, -0.5}});
  EXPECT_LT(inline_pair, 0.3);
  EXPECT_GT(l_shaped, 0.9);
}

TEST(MultiView, ViewsThatCannotBeMatchedAreRefusedByNumber) {
  const cv::Mat l = texture(10, 30, 1), v = texture(10, 30, 2);
  TriSgmOptions o;
  o.maxdisp = 8;
  const auto message = [&](const std::vector<MatchedView>& views) {
    return testing::thrown_message([&] { multi_view_sgm(l, views, o); });
  };
  EXPECT_NE(message({}).find("no view"), std::string::npos);
  EXPECT_NE(message({{v, ViewAxis::kHorizontal, 1}, {cv::Mat(), ViewAxis::kVertical, 1}})
                .find("view 2: the image is empty"),
            std::string::npos);
  EXPECT_NE(message({{texture(10, 31, 2), ViewAxis::kHorizontal, 1}}).find("view 1: 31x10 pixels"),
            std::string::npos);
  EXPECT_NE(message({{v, ViewAxis::kHorizontal, 0}}).find("view 1: its share"), std::string::npos);
  EXPECT_NE(message({{v, ViewAxis::kVertical, -0.5}, {v, ViewAxis::kVertical, -0.5}})
                .find("view 2 lies where view 1 lies"),
            std::string::npos);
  EXPECT_THROW(parse_view_axis("diagonal"), Error);
  EXPECT_EQ(parse_view_axis(view_axis_name(ViewAxis::kVertical)), ViewAxis::kVertical);
}

}  // namespace
}  // namespace tristereo
