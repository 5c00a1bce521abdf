#include "infer/veto_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "infer/matcher_agreement.h"

namespace tristereo {
namespace {

struct Inputs {
  cv::Mat left, matcher, matcher_confidence, network, network_confidence;
};

// Random views and disparities, a third of tri-sgm's pixels holes.
Inputs random_inputs(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0, 1), disparity(1, 90);
  Inputs in{cv::Mat(rows, cols, CV_32FC3), cv::Mat(rows, cols, CV_32FC1),
            cv::Mat(rows, cols, CV_32FC1), cv::Mat(rows, cols, CV_32FC1),
            cv::Mat(rows, cols, CV_32FC1)};
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      in.left.at<cv::Vec3f>(y, x) = {unit(rng), unit(rng), unit(rng)};
      in.matcher.at<float>(y, x) = unit(rng) < 0.33f ? 0.f : disparity(rng);
      in.matcher_confidence.at<float>(y, x) = unit(rng);
      in.network.at<float>(y, x) = disparity(rng);
      in.network_confidence.at<float>(y, x) = unit(rng);
    }
  }
  return in;
}

// The k x k mean at (y, x), indices clamped to the image (replicated borders), in double.
double naive_box(const cv::Mat& a, int y, int x, int k) {
  double sum = 0;
  for (int dy = -k / 2; dy <= k / 2; ++dy) {
    for (int dx = -k / 2; dx <= k / 2; ++dx) {
      sum += a.at<float>(std::clamp(y + dy, 0, a.rows - 1), std::clamp(x + dx, 0, a.cols - 1));
    }
  }
  return sum / (k * k);
}

// Each feature of kVetoFeatures at (y, x) as its comment defines it, by direct search.
std::vector<double> naive_features(const Inputs& in, int y, int x) {
  const cv::Mat& m = in.matcher;
  cv::Mat grey(m.size(), CV_32FC1), texture(m.size(), CV_32FC1), kept(m.size(), CV_32FC1);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      const cv::Vec3f v = in.left.at<cv::Vec3f>(r, c);
      grey.at<float>(r, c) = (v[0] + v[1] + v[2]) / 3;
      kept.at<float>(r, c) = m.at<float>(r, c) > 0 ? 1.f : 0.f;
    }
  }
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      const float g = grey.at<float>(r, c);
      const float dx = c + 1 < m.cols ? std::abs(grey.at<float>(r, c + 1) - g) : 0.f;
      const float dy = r + 1 < m.rows ? std::abs(grey.at<float>(r + 1, c) - g) : 0.f;
      texture.at<float>(r, c) = dx + dy;
    }
  }
  // The kept values in the 5 x 5 window (replicated borders), as the box means count them.
  double n = 0, sum = 0, square = 0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const float v =
          m.at<float>(std::clamp(y + dy, 0, m.rows - 1), std::clamp(x + dx, 0, m.cols - 1));
      if (v > 0) n += 1, sum += v, square += double(v) * v;
    }
  }
  const double count = std::max(n / 25, 1e-3), mean = sum / 25 / count;
  const double spread = std::sqrt(std::max(square / 25 / count - mean * mean, 0.0));
  double l = 0, r = 0;  // the nearest kept values left and right of x, x itself left out
  for (int c = x - 1; c >= 0 && l == 0; --c) l = std::max(0.f, m.at<float>(y, c));
  for (int c = x + 1; c < m.cols && r == 0; ++c) r = std::max(0.f, m.at<float>(y, c));
  const double dropped = l > 0 && r > 0 ? std::min(l, r) : std::max(l, r);
  const double s = m.at<float>(y, x), net = in.network.at<float>(y, x);
  const auto clip = [](double v) { return std::clamp(v, -4.0, 4.0); };
  return {in.matcher_confidence.at<float>(y, x),
          s / 128,
          clip((dropped - s) / 16),
          10 * naive_box(texture, y, x, 5),
          naive_box(kept, y, x, 9),
          spread / 8,
          clip((mean - s) / 8),
          in.network_confidence.at<float>(y, x),
          net / 128,
          clip((net - s) / 16),
          std::min(std::abs(net - s) / 16, 4.0),
          clip((net - dropped) / 16)};
}

// A model of random layers `widths` (inputs first).
VetoModel random_model(const std::vector<int>& widths, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0, 0.7f);
  VetoModel model;
  for (size_t i = 0; i + 1 < widths.size(); ++i) {
    VetoModel::Layer l{cv::Mat(widths[i + 1], widths[i], CV_32FC1),
                       cv::Mat(1, widths[i + 1], CV_32FC1)};
    for (float& w : cv::Mat_<float>(l.weight)) w = normal(rng);
    for (float& b : cv::Mat_<float>(l.bias)) b = normal(rng);
    model.layers.push_back(l);
  }
  return model;
}

double naive_probability(const VetoModel& model, std::vector<double> h) {
  for (size_t i = 0; i < model.layers.size(); ++i) {
    const VetoModel::Layer& l = model.layers[i];
    std::vector<double> next(static_cast<size_t>(l.weight.rows));
    for (int o = 0; o < l.weight.rows; ++o) {
      double v = l.bias.at<float>(0, o);
      for (int k = 0; k < l.weight.cols; ++k) v += l.weight.at<float>(o, k) * h[size_t(k)];
      next[size_t(o)] = i + 1 < model.layers.size() ? std::max(v, 0.0) : v;
    }
    h = next;
  }
  return 1 / (1 + std::exp(-h[0]));
}

TEST(VetoModel, FeaturesAndProbabilitiesMatchANaiveSearchInDouble) {
  const Inputs in = random_inputs(13, 29, 7);
  const VetoModel model = random_model({kVetoFeatureCount, 9, 5, 1}, 3);
  const cv::Mat f =
      veto_features(in.left, in.matcher, in.matcher_confidence, in.network, in.network_confidence);
  const cv::Mat p = veto_probability(model, f);
  ASSERT_EQ(f.rows, 13 * 29);
  ASSERT_EQ(p.rows, 13 * 29);
  double worst_feature = 0, worst_probability = 0;
  for (int y = 0; y < 13; ++y) {
    for (int x = 0; x < 29; ++x) {
      const std::vector<double> want = naive_features(in, y, x);
      for (int k = 0; k < kVetoFeatureCount; ++k) {
        worst_feature =
            std::max(worst_feature, std::abs(f.at<float>(y * 29 + x, k) - want[size_t(k)]));
      }
      worst_probability = std::max(
          worst_probability, std::abs(p.at<float>(y * 29 + x) - naive_probability(model, want)));
    }
  }
  EXPECT_LT(worst_feature, 1e-4);
  EXPECT_LT(worst_probability, 1e-5);
}

// One layer that reads |network - tri-sgm| / 16: p > 0.5 exactly where they differ by > 16 px.
VetoModel distance_model() {
  VetoModel model;
  VetoModel::Layer l{cv::Mat::zeros(1, kVetoFeatureCount, CV_32FC1), cv::Mat(1, 1, CV_32FC1)};
  l.weight.at<float>(0, 10) = 10;  // network_matcher_distance
  l.bias.at<float>(0, 0) = -10;
  model.layers.push_back(l);
  return model;
}

TEST(VetoModel, VetoedPixelsBecomeHolesAndOnlyTriplesTakeTheModel) {
  // One row, network 40 everywhere; tri-sgm: 30 (10 px off: kept), 0 (a hole), 10 (30 px off:
  // vetoed), 39.5.
  const cv::Mat network(1, 4, CV_32FC1, cv::Scalar(40.f)),
      matcher = (cv::Mat_<float>(1, 4) << 30.f, 0.f, 10.f, 39.5f),
      confidence(1, 4, CV_32FC1, cv::Scalar(0.2f)), left(1, 4, CV_32FC3, cv::Scalar::all(0.5));
  const auto model = std::make_shared<const VetoModel>(distance_model());
  const cv::Mat out =
      without_learned_vetoed(*model, left, matcher, confidence, network, confidence);
  const cv::Mat want = (cv::Mat_<float>(1, 4) << 30.f, 0.f, 0.f, 39.5f);
  EXPECT_EQ(cv::norm(out, want, cv::NORM_INF), 0);

  // In the agreement step the vetoed pixel takes the background (the smaller neighbour, 30), the
  // hand veto (off here) decides nothing; without the Left view the model is refused.
  MatcherAgreement a{1.0, 0.01, MatcherHoles::kBackground, 0};
  a.veto_model = model;
  const cv::Mat taken = take_agreeing(network, matcher, a, confidence, confidence, left);
  EXPECT_FLOAT_EQ(taken.at<float>(0, 2), 30.f);
  EXPECT_FLOAT_EQ(taken.at<float>(0, 0), 30.f);
  EXPECT_THROW(take_agreeing(network, matcher, a, confidence, confidence), Error);

  Sample triple, pair;
  pair.binocular = true;
  EXPECT_EQ(agreement_for(triple, a).veto_model, model);
  EXPECT_EQ(agreement_for(pair, a).veto_model, nullptr);
}

TEST(VetoModel, AModelOfSomeFeaturesReadsThoseAsOneOfAllWithTheOthersWeighedZero) {
  const Inputs in = random_inputs(11, 17, 5);
  VetoModel some = random_model({3, 6, 1}, 8);
  some.inputs = {0, 4, 9};  // matcher_confidence, kept_share, network_minus_matcher
  VetoModel all = some;
  all.layers[0].weight = cv::Mat::zeros(6, kVetoFeatureCount, CV_32FC1);
  for (int c = 0; c < 3; ++c) {
    some.layers[0].weight.col(c).copyTo(all.layers[0].weight.col(some.inputs[size_t(c)]));
  }
  all.inputs.clear();
  const cv::Mat f =
      veto_features(in.left, in.matcher, in.matcher_confidence, in.network, in.network_confidence);
  EXPECT_LT(cv::norm(veto_probability(some, f), veto_probability(all, f), cv::NORM_INF), 1e-6);
}

// A one-layer model on tri-sgm's disparity alone: p > 0.5 where it exceeds 64 px.
VetoModel far_matcher_model() {
  VetoModel model;
  model.inputs = {1};  // matcher (/ 128)
  model.layers.push_back(
      {cv::Mat(1, 1, CV_32FC1, cv::Scalar(100.f)), cv::Mat(1, 1, CV_32FC1, cv::Scalar(-50.f))});
  return model;
}

TEST(VetoModel, APairsModelVetoesBesideTheRuleAndTriplesIgnoreIt) {
  // One row, the network 40 and sure everywhere; tri-sgm 35 (unsure, 5 px off: kept), 10 (unsure,
  // 30 px off: the rule's), 70 (sure: not the rule's, but beyond the model's 64 px), 38.
  const cv::Mat network(1, 4, CV_32FC1, cv::Scalar(40.f)),
      network_confidence(1, 4, CV_32FC1, cv::Scalar(0.9f)),
      matcher = (cv::Mat_<float>(1, 4) << 35.f, 10.f, 70.f, 38.f),
      confidence = (cv::Mat_<float>(1, 4) << 0.2f, 0.2f, 0.9f, 0.9f),
      left(1, 4, CV_32FC3, cv::Scalar::all(0.5));
  // Holes take the network's value, so that a vetoed pixel reads 40.
  MatcherAgreement a{1.0, 0.01, MatcherHoles::kNetwork, 12};
  a.pair_veto_model = std::make_shared<const VetoModel>(far_matcher_model());
  Sample triple, pair;
  pair.binocular = true;
  const auto take = [&](const MatcherAgreement& agreement) {
    return take_agreeing(network, matcher, agreement, confidence, network_confidence, left);
  };
  const cv::Mat both = (cv::Mat_<float>(1, 4) << 35.f, 40.f, 40.f, 38.f);
  EXPECT_EQ(cv::norm(take(agreement_for(pair, a)), both, cv::NORM_INF), 0);
  const cv::Mat rule = (cv::Mat_<float>(1, 4) << 35.f, 40.f, 70.f, 38.f);
  EXPECT_EQ(agreement_for(triple, a).pair_veto_model, nullptr);
  EXPECT_EQ(cv::norm(take(agreement_for(triple, a)), rule, cv::NORM_INF), 0);
  // With the rule off (0) the model alone decides.
  MatcherAgreement model_alone = a;
  model_alone.veto_difference = 0;
  const cv::Mat model = (cv::Mat_<float>(1, 4) << 35.f, 10.f, 40.f, 38.f);
  EXPECT_EQ(cv::norm(take(agreement_for(pair, model_alone)), model, cv::NORM_INF), 0);
  EXPECT_THROW(take_agreeing(network, matcher, a, confidence, network_confidence), Error);
}

// A valid model file's JSON with one layer of `inputs` inputs, reading `names` (all: empty).
nlohmann::json model_json(int inputs = kVetoFeatureCount, std::vector<std::string> names = {}) {
  nlohmann::json features = nlohmann::json::array();
  if (names.empty()) names.assign(std::begin(kVetoFeatures), std::end(kVetoFeatures));
  for (const std::string& f : names) features.push_back(f);
  return {{"format", "tristereo-veto-mlp"},
          {"version", 1},
          {"features", features},
          {"threshold", 0.5},
          {"layers", {{{"weight", {std::vector<double>(size_t(inputs), 0.1)}}, {"bias", {0.2}}}}}};
}

void expect_refused(const nlohmann::json& j, const std::string& names) {
  try {
    parse_veto_model(j.dump(), "m.json");
    ADD_FAILURE() << "accepted: " << names;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("m.json"), std::string::npos) << what;
    EXPECT_NE(what.find(names), std::string::npos) << what;
  }
}

TEST(VetoModel, AModelFileIsCheckedFieldByFieldAndTheBundledOneReads) {
  const VetoModel m = parse_veto_model(model_json().dump(), "m.json");
  ASSERT_EQ(m.layers.size(), 1u);
  EXPECT_FLOAT_EQ(m.layers[0].weight.at<float>(0, 3), 0.1f);
  EXPECT_DOUBLE_EQ(m.threshold, 0.5);

  nlohmann::json j = model_json();
  j["extra"] = 1;
  expect_refused(j, "unknown veto model field 'extra'");
  j = model_json();
  std::swap(j["features"][0], j["features"][1]);
  expect_refused(j, "'features' must list");
  j = model_json();
  j["threshold"] = 1.5;
  expect_refused(j, "'threshold'");
  expect_refused(model_json(5), "layer 0: expected a weight of 12 inputs");
  j = model_json();
  j["layers"][0]["weight"][0][2] = "x";
  expect_refused(j, "layer 0 weight: entry [0][2] is not a number");
  j = model_json();
  j["layers"][0]["bias"][0] = 1e300;  // beyond float: inf
  expect_refused(j, "layer 0 bias: entry [0][0] is not a number of magnitude at most 1e6");
  j = model_json();
  j["layers"][0]["bias"] = {0.1, 0.2};
  expect_refused(j, "layer 0: expected a weight");
  j = model_json();
  j["version"] = 2;
  expect_refused(j, "not a veto model");
  // Found by scripts/fuzz.sh: a format that is a number threw nlohmann's type_error, not an
  // Error naming the file.
  j = model_json();
  j["format"] = 1;
  expect_refused(j, "not a veto model");
  EXPECT_THROW(parse_veto_model("{", "m.json"), Error);
  EXPECT_THROW(read_veto_model("/nonexistent/veto.json"), Error);

  const auto bundled = named_veto_model("bundled");
  ASSERT_NE(bundled, nullptr);
  EXPECT_EQ(bundled->layers.size(), 3u);
  EXPECT_TRUE(bundled->inputs.empty());
  EXPECT_EQ(named_veto_model("none"), nullptr);
}

TEST(VetoModel, AModelFileMayNameSomeFeaturesInTheToolsOrder) {
  const VetoModel m = parse_veto_model(model_json(2, {"matcher", "network"}).dump(), "m.json");
  EXPECT_EQ(m.inputs, (std::vector<int>{1, 8}));
  EXPECT_EQ(m.input_count(), 2);
  expect_refused(model_json(12, {"matcher", "network"}), "layer 0: expected a weight of 2 inputs");
  expect_refused(model_json(2, {"network", "matcher"}), "or some of them, in order");
  expect_refused(model_json(2, {"matcher", "matcher"}), "or some of them, in order");
  expect_refused(model_json(1, {"disparity"}), "or some of them, in order");
  nlohmann::json j = model_json();
  j["features"] = nlohmann::json::array();
  expect_refused(j, "'features' must list");

  // The bundled pairs' model reads tri-sgm's own evidence, none of the network's.
  const auto pair = named_pair_veto_model("bundled");
  ASSERT_NE(pair, nullptr);
  ASSERT_FALSE(pair->inputs.empty());
  EXPECT_LT(pair->inputs.back(), 7);
  EXPECT_EQ(named_pair_veto_model("none"), nullptr);
}

}  // namespace
}  // namespace tristereo
