#include "classical/cost_network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "classical/tri_sgm.h"
#include "random_grey.h"
#include "test_util.h"

namespace tristereo {
namespace {

using testing::random_grey;

// A network of random weights: 1 -> c -> ... -> c, `layers` 3 x 3 convolutions.
CostNetwork random_network(int layers, int channels, int seed) {
  cv::RNG rng(seed);
  CostNetwork n;
  int inputs = 1;
  for (int i = 0; i < layers; ++i) {
    CostNetwork::Layer l{cv::Mat(channels, inputs * 9, CV_32F), cv::Mat(1, channels, CV_32F)};
    rng.fill(l.weight, cv::RNG::NORMAL, 0, 1.0 / std::sqrt(inputs * 9.0));
    rng.fill(l.bias, cv::RNG::NORMAL, 0, 0.1);
    n.layers.push_back(l);
    inputs = channels;
  }
  return n;
}

// A smooth random texture (random grey blurred), so that features vary and matter.
cv::Mat texture(int h, int w, int seed) {
  cv::Mat g = random_grey(h, w, seed), out;
  cv::GaussianBlur(g, out, cv::Size(5, 5), 1.0);
  cv::normalize(out, out, 0, 255, cv::NORM_MINMAX);
  return out;
}

TEST(CostNetwork, FastKernelEqualsTheReference) {
  // 6 channels: one block of four and two single ones.
  const CostNetwork n = random_network(3, 6, 1);
  const cv::Mat g = texture(17, 41, 2);
  const CostFeatures fast = cost_features(n, g, 2, CostNetworkKernel::kFast);
  const CostFeatures ref = cost_features(n, g, 1, CostNetworkKernel::kReference);
  ASSERT_EQ(fast.data.size(), size_t(17) * 41 * 6);
  ASSERT_EQ(ref.data.size(), fast.data.size());
  double worst = 0;
  for (size_t i = 0; i < ref.data.size(); ++i)
    worst = std::max(worst, double(std::abs(fast.data[i] - ref.data[i])));
  EXPECT_LT(worst, 1e-5);
  // Unit length at every pixel.
  for (int y = 0; y < 17; y += 4)
    for (int x = 0; x < 41; x += 5) {
      double s = 0;
      for (int c = 0; c < 6; ++c) s += std::pow(fast.row(y)[c * 41 + x], 2);
      EXPECT_NEAR(s, 1.0, 1e-5);
    }
}

TEST(CostNetwork, StandardisedInputIgnoresGainAndOffset) {
  const CostNetwork n = random_network(2, 4, 3);
  cv::Mat g, brighter;
  texture(12, 20, 4).convertTo(g, CV_8U, 0.47);  // 0 .. 120
  g.convertTo(brighter, CV_8U, 2, 10);           // exact: 10 .. 250, no clipping
  const CostFeatures a = cost_features(n, g, 1), b = cost_features(n, brighter, 1);
  double worst = 0;
  for (size_t i = 0; i < a.data.size(); ++i)
    worst = std::max(worst, double(std::abs(a.data[i] - b.data[i])));
  EXPECT_LT(worst, 1e-4);
}

TEST(CostNetwork, MismatchedLayersAreAnErrorNamingTheLayer) {
  CostNetwork n = random_network(2, 4, 5);
  n.layers[1].weight = cv::Mat(4, 5 * 9, CV_32F, cv::Scalar(0));
  try {
    n.validate();
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("layer 1"), std::string::npos) << e.what();
  }
}

// The learned cost from its definition, in double: twice (the wide pair alone) the rounded
// scale * (1 - <f_L(x), f_R(x - d)>), plus the census distance weighted by the census weight, at
// most 63; 126 where x - d leaves the image. One pair is matched: the pair settings hold.
TEST(CostNetwork, LearnedCostEqualsANaiveLoopOverTheFeatures) {
  const CostNetwork n = random_network(2, 8, 6);
  const cv::Mat l = texture(9, 40, 7), r = texture(9, 40, 8);
  const CostFeatures fl = cost_features(n, l, 1, CostNetworkKernel::kReference),
                     fr = cost_features(n, r, 1, CostNetworkKernel::kReference);
  const CensusImage cl = census_transform(l), cr = census_transform(r);
  for (const double census_weight : {0.0, 0.5}) {
    TriSgmOptions o;
    o.maxdisp = 12;
    o.views = TriSgmViews::kWide;
    o.cost = TriSgmCost::kLearned;
    o.cost_network = std::make_shared<const CostNetwork>(n);
    o.gradient_weight = 0;
    o.pair_learned_scale = 20;
    o.pair_census_weight = census_weight;
    o.learned_scale = 50;  // the triples' settings, not read here
    o.census_weight = 2;
    const Volume<uint8_t> cost = tri_sgm_cost({l, cv::Mat(), r}, o);
    int exact = 0, total = 0;
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 40; ++x)
        for (int d = 0; d < 12; ++d) {
          int expected = 126;
          if (x - d >= 0) {
            double s = 0;
            for (int c = 0; c < 8; ++c)
              s += double(fl.row(y)[c * 40 + x]) * double(fr.row(y)[c * 40 + x - d]);
            const double hamming = __builtin_popcountll(cl.at(y, x) ^ cr.at(y, x - d));
            const double learned = std::floor(20 * (1 - s) + 0.5);
            expected = 2 * static_cast<int>(
                               std::min(63.0, learned + std::floor(census_weight * hamming + 0.5)));
          }
          const int got = cost.at(y, x)[d];
          ASSERT_LE(std::abs(got - expected), 2) << y << " " << x << " " << d;
          exact += got == expected;
          ++total;
        }
    EXPECT_GE(exact, total - 3) << census_weight;  // float sums may round the other way at a half
  }
}

// Where both pairs are matched the triples' learned settings hold, where one pair is the pairs';
// the learned cost differs from census either way.
TEST(CostNetwork, TriplesAndPairsTakeTheirOwnLearnedSettings) {
  cv::Mat views[3];
  for (int i = 0; i < 3; ++i) {
    cv::Mat grey = texture(24, 64, 11 + i), rgb;
    cv::cvtColor(grey, rgb, cv::COLOR_GRAY2RGB);
    rgb.convertTo(views[i], CV_32FC3, 1 / 255.0);
  }
  TriSgmOptions o;
  o.maxdisp = 16;
  o.cost = TriSgmCost::kLearned;
  o.cost_network = std::make_shared<const CostNetwork>(random_network(2, 4, 12));
  const auto run = [&](const TriSgmOptions& c, const cv::Mat& middle) {
    return tri_sgm(views[0], middle, views[2], c).disparity;
  };
  const auto same = [](const cv::Mat& a, const cv::Mat& b) {
    return cv::norm(a, b, cv::NORM_INF) == 0;
  };
  TriSgmOptions pair_changed = o, triple_changed = o, census = o;
  pair_changed.pair_learned_scale = 40;
  pair_changed.pair_census_weight = 0;
  triple_changed.learned_scale = 8;
  triple_changed.census_weight = 1;
  census.cost = TriSgmCost::kCensus;
  EXPECT_TRUE(same(run(o, views[1]), run(pair_changed, views[1])));
  EXPECT_FALSE(same(run(o, views[1]), run(triple_changed, views[1])));
  EXPECT_FALSE(same(run(o, views[1]), run(census, views[1])));
  EXPECT_TRUE(same(run(o, cv::Mat()), run(triple_changed, cv::Mat())));
  EXPECT_FALSE(same(run(o, cv::Mat()), run(pair_changed, cv::Mat())));
  EXPECT_FALSE(same(run(o, cv::Mat()), run(census, cv::Mat())));
  EXPECT_EQ(parse_tri_sgm_cost(tri_sgm_cost_name(TriSgmCost::kLearned)), TriSgmCost::kLearned);
  EXPECT_THROW(parse_tri_sgm_cost("auto"), std::exception);
}

// The features equal those of the training script's network (PyTorch's convolutions) on the
// same weights: the file format and the layers mean the same on both sides.
TEST(CostNetwork, FeaturesEqualPyTorchsOnTheSameWeights) {
  TRISTEREO_REQUIRE_PYTHON_TORCH();
  testing::TempDir dir;
  const CostNetwork n = random_network(3, 5, 9);
  nlohmann::json layers = nlohmann::json::array();
  for (const auto& l : n.layers) {
    nlohmann::json w = nlohmann::json::array();
    for (int o = 0; o < l.weight.rows; ++o)
      w.push_back(
          std::vector<float>(l.weight.ptr<float>(o), l.weight.ptr<float>(o) + l.weight.cols));
    layers.push_back(
        {{"weight", w},
         {"bias", std::vector<float>(l.bias.ptr<float>(0), l.bias.ptr<float>(0) + l.bias.cols)}});
  }
  std::ofstream(dir.file("net.json")) << nlohmann::json{{"format", "tristereo-cost-network"},
                                                        {"version", 1},
                                                        {"kernel", 3},
                                                        {"input", "standardised grey"},
                                                        {"layers", layers}};
  const cv::Mat g = texture(23, 31, 10);
  cv::imwrite(dir.file("grey.png"), g);
  const CostFeatures f = cost_features(n, g, 2);
  std::ofstream(dir.file("features.f32"), std::ios::binary)
      .write(reinterpret_cast<const char*>(f.data.data()), f.data.size() * sizeof(float));
  EXPECT_EQ(testing::run_python(testing::source_path("tests/python/cost_network_check.py") + " " +
                                dir.path().string()),
            0);
}

}  // namespace
}  // namespace tristereo
