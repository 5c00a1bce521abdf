#include "model/tristereo_net.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/state_dict.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::string python_shape(const torch::Tensor& t) {
  std::string s = "(";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  if (t.dim() == 1) s += ",";
  return s + ")";
}

TriStereoNet small_net(const std::string& variant, int64_t maxdisp = 32) {
  torch::manual_seed(7);
  ModelConfig c;
  c.variant = variant;
  c.maxdisp = maxdisp;
  return TriStereoNet(c);
}

torch::Tensor images(int64_t h, int64_t w, int64_t seed) {
  torch::manual_seed(seed);
  return torch::rand({1, 3, h, w});
}

TEST(TriStereoNet, StateDictMatchesSpecKeysAndShapes) {
  std::ifstream in(testing::source_path("data/spec/state_dict_keys.txt"));
  ASSERT_TRUE(in);
  std::vector<std::string> expected;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') expected.push_back(line);
  }
  TriStereoNet net{ModelConfig{}};
  std::vector<std::string> got;
  for (const auto& [key, t] : module_state_dict(*net)) got.push_back(key + " " + python_shape(t));
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "entry " << i;
}

TEST(TriStereoNet, ParameterCountsMatchPaper) {
  TriStereoNet net{ModelConfig{}};
  const auto counts = inference_parameter_counts(*net);
  const std::vector<std::pair<std::string, int64_t>> expected = {{"feature_extraction", 2949920},
                                                                 {"dres0", 62336},
                                                                 {"dres1", 55424},
                                                                 {"ga", 1856},
                                                                 {"dres2", 1112192},
                                                                 {"classif1", 28576}};
  EXPECT_EQ(counts, expected);
  int64_t total = 0;
  for (const auto& [name, n] : counts) total += n;
  EXPECT_EQ(total, 4210304);
}

TEST(TriStereoNet, VariantSpecificShapes) {
  auto shape_of = [](const std::string& variant, const std::string& key) {
    TriStereoNet net = small_net(variant);
    for (const auto& [k, t] : module_state_dict(*net)) {
      if (k == key) return python_shape(t);
    }
    return std::string("absent");
  };
  EXPECT_EQ(shape_of("cost_cat", "dres0.0.0.weight"), "(32, 80, 3, 3, 3)");
  EXPECT_EQ(shape_of("cost_ga", "ga.narrow.0.weight"), "(40, 1, 3, 3, 3)");
  EXPECT_EQ(shape_of("hg_ga", "ga.wide.0.weight"), "(32, 1, 3, 3, 3)");
  EXPECT_EQ(shape_of("pre_hg_avg", "ga.wide.0.weight"), "absent");
}

TEST(TriStereoNet, EveryVariantGivesFiniteDisparityOfInputSize) {
  const auto left = images(64, 128, 1), middle = images(64, 128, 2), right = images(64, 128, 3);
  for (const auto& variant : variant_names()) {
    SCOPED_TRACE(variant);
    TriStereoNet net = small_net(variant);
    net->eval();
    torch::NoGradGuard no_grad;
    auto out = net->forward(normalize_imagenet(left), normalize_imagenet(middle),
                            normalize_imagenet(right));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].sizes(), (std::vector<int64_t>{1, 64, 128}));
    EXPECT_TRUE(torch::isfinite(out[0]).all().item<bool>());
    EXPECT_GE(out[0].min().item<float>(), 0.0f);
    EXPECT_LE(out[0].max().item<float>(), 31.0f);
  }
}

TEST(TriStereoNet, TrainingReachesEveryParameterThroughBothHeads) {
  const auto left = normalize_imagenet(images(32, 64, 1));
  const auto middle = normalize_imagenet(images(32, 64, 2));
  const auto right = normalize_imagenet(images(32, 64, 3));
  for (const auto& variant : variant_names()) {
    SCOPED_TRACE(variant);
    TriStereoNet net = small_net(variant);
    net->train();
    auto out = net->forward(left, middle, right);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0].sizes(), out[1].sizes());
    (0.5 * out[0].mean() + out[1].mean()).backward();
    for (const auto& p : net->named_parameters()) {
      ASSERT_TRUE(p.value().grad().defined()) << p.key();
      EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
    }
  }
}

TEST(TriStereoNet, EvalIsDeterministic) {
  TriStereoNet net = small_net(kDefaultVariant);
  const auto l = images(64, 128, 1), m = images(64, 128, 2), r = images(64, 128, 3);
  const auto a = net->predict(l, m, r);
  const auto b = net->predict(l, m, r);
  EXPECT_TRUE(torch::equal(a, b));
}

TEST(TriStereoNet, PredictPadsTopRightAndCropsBack) {
  TriStereoNet net = small_net(kDefaultVariant);
  // 50 x 70 pads to 64 x 80 (14 rows on top, 10 columns on the right).
  const auto l = images(50, 70, 1), m = images(50, 70, 2), r = images(50, 70, 3);
  const auto disp = net->predict(l, m, r);
  ASSERT_EQ(disp.sizes(), (std::vector<int64_t>{1, 50, 70}));
  auto pad = [](const torch::Tensor& x) {
    return torch::constant_pad_nd(normalize_imagenet(x), {0, 10, 14, 0}, 0.0);
  };
  net->eval();
  torch::NoGradGuard no_grad;
  const auto full = net->forward(pad(l), pad(m), pad(r))[0];
  EXPECT_TRUE(torch::equal(disp, full.narrow(1, 14, 50).narrow(2, 0, 70)));
}

TEST(TriStereoNet, BinocularDeploymentFeedsRightAsMiddleAtRatioOne) {
  TriStereoNet net = small_net(kDefaultVariant);
  const auto l = images(64, 64, 1), r = images(64, 64, 3);
  EXPECT_TRUE(torch::equal(net->predict_pair(l, r), net->predict(l, r, r, 0, {}, 1.0)));
}

TEST(TriStereoNet, BinocularVariantsIgnoreTheUnusedView) {
  const auto l = images(32, 64, 1), m = images(32, 64, 2), r = images(32, 64, 3);
  const auto other = images(32, 64, 9);
  TriStereoNet lr = small_net("LR");
  EXPECT_TRUE(torch::equal(lr->predict(l, m, r), lr->predict(l, other, r)));
  EXPECT_FALSE(torch::equal(lr->predict(l, m, r), lr->predict(l, m, other)));
  TriStereoNet lm = small_net("LM");
  EXPECT_TRUE(torch::equal(lm->predict(l, m, r), lm->predict(l, m, other)));
}

TEST(TriStereoNet, BaselineRatioChangesTheAlignment) {
  ModelConfig c;
  c.maxdisp = 32;
  torch::manual_seed(7);
  TriStereoNet r2(c);
  c.ratio = 3.0;
  TriStereoNet r3(c);
  load_state_dict(*r3, module_state_dict(*r2));
  const auto l = images(32, 64, 1), m = images(32, 64, 2), r = images(32, 64, 3);
  EXPECT_FALSE(torch::equal(r2->predict(l, m, r), r3->predict(l, m, r)));
  // A call's own ratio is that network's, and leaves the network's as it was; so do calls
  // interleaved at other ratios (each ratio's matrix is kept apart).
  const torch::Tensor at3 = r3->predict(l, m, r);
  EXPECT_TRUE(torch::equal(r2->predict(l, m, r, 0, {}, 3.0), at3));
  EXPECT_DOUBLE_EQ(r2->config().ratio, 2.0);
  EXPECT_TRUE(torch::equal(r2->predict(l, m, r), r3->predict(l, m, r, 0, {}, 2.0)));
  EXPECT_TRUE(torch::equal(r2->predict(l, m, r, 0, {}, 3.0), at3));
  r2->eval();
  r3->eval();
  torch::NoGradGuard no_grad;
  const auto n = [](const torch::Tensor& x) { return normalize_imagenet(x); };
  EXPECT_TRUE(
      torch::equal(r2->forward(n(l), n(m), n(r), {}, 3.0)[0], r3->forward(n(l), n(m), n(r))[0]));
  EXPECT_THROW(r2->predict(l, m, r, 0, {}, 0.5), Error);
  EXPECT_THROW(r2->predict(l, m, r, 0, {}, ModelConfig::kMaxRatio + 1), Error);
}

TEST(TriStereoNet, RejectsBadConfigAndInputs) {
  ModelConfig c;
  c.maxdisp = 40;
  EXPECT_THROW(TriStereoNet{c}, Error);
  c.maxdisp = 32;
  c.ratio = 0.5;
  EXPECT_THROW(TriStereoNet{c}, Error);
  TriStereoNet net = small_net(kDefaultVariant);
  EXPECT_THROW(net->predict(images(32, 64, 1), images(32, 48, 2), images(32, 64, 3)), Error);
  EXPECT_THROW(net->forward(torch::zeros({1, 3, 30, 64}), torch::zeros({1, 3, 30, 64}),
                            torch::zeros({1, 3, 30, 64})),
               Error);
}

}  // namespace
}  // namespace tristereo
