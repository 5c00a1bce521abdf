#include "eval/evaluation.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "data/batch.h"
#include "plane_dataset.h"

namespace tristereo {
namespace {

using Planes = testing::PlaneDataset;

std::vector<std::unique_ptr<DisparityMethod>> classical_methods() {
  std::vector<std::unique_ptr<DisparityMethod>> methods;
  auto none = []() -> std::unique_ptr<DisparityMethod> { return nullptr; };
  MethodSettings m;
  m.range = 32;
  m.method = MethodKind::kSgbm;
  methods.push_back(make_disparity_method(m, none));
  m.method = MethodKind::kTriSgm;
  m.tri_sgm.fill = true;
  methods.push_back(make_disparity_method(m, none));
  return methods;
}

TEST(Evaluation, ScoresEveryMethodOnEachSampleOnTheSamePixelsAsMeasuredDirectly) {
  const Planes data(3);
  const auto methods = classical_methods();
  EvaluationOptions o;
  o.maxdisp = 32;
  std::vector<std::string> seen;
  const std::vector<MethodScore> scores =
      evaluate(data, methods, o, [&](const Sample& s, const std::vector<SampleResult>& r) {
        ASSERT_EQ(r.size(), 2u);
        seen.push_back(s.id);
        // What each method was scored on is its own output, measured on the sample's truth.
        for (size_t k = 0; k < r.size(); ++k) {
          const cv::Mat direct = methods[k]->predict(s, nullptr, nullptr);
          EXPECT_EQ(cv::norm(direct, r[k].disparity, cv::NORM_INF), 0);
          const DisparityMetrics m =
              finalize(measure_disparity(map_to_tensor(direct), map_to_tensor(s.disparity.value),
                                         map_to_tensor(s.disparity.valid), 32)
                           .all);
          EXPECT_DOUBLE_EQ(r[k].metrics.epe, m.epe);
          EXPECT_EQ(r[k].metrics.pixels, m.pixels);
        }
      });
  EXPECT_EQ(seen, (std::vector<std::string>{"plane0", "plane1", "plane2"}));
  ASSERT_EQ(scores.size(), 2u);
  EXPECT_EQ(scores[0].name, "sgbm_narrow");
  EXPECT_EQ(scores[1].name, "tri_sgm");
  EXPECT_FALSE(scores[0].pool);
  ASSERT_TRUE(scores[1].pool);
  EXPECT_EQ(scores[1].curves.size(), 3u);
  for (const MethodScore& s : scores) {
    EXPECT_EQ(s.ids, seen);
    EXPECT_EQ(s.total.all.pixels, 3 * 48 * 96);  // every pixel's truth is in range
    EXPECT_LT(s.mean_over_samples().epe, 1.0) << s.name;
    double mean = 0;
    for (const DisparityMetrics& m : s.per_sample) mean += m.epe / 3;
    EXPECT_NEAR(s.mean_over_samples().epe, mean, 1e-12);
  }
}

TEST(Evaluation, SamplesStrideSparseAndPairModeAreTheSamplesAndPixelsScored) {
  const Planes data(5);
  const auto methods = classical_methods();
  EvaluationOptions o;
  o.maxdisp = 32;
  o.samples = 4;  // of those, 1 and 3
  o.first = 1;
  o.stride = 2;
  o.pair_mode = true;
  o.min_confidence = 0.5;
  bool pairs = true;
  const auto scores = evaluate(data, methods, o, [&](const Sample& s, const auto&) {
    pairs = pairs && s.binocular && s.middle.data == s.right.data;
  });
  EXPECT_TRUE(pairs);
  EXPECT_EQ(scores[0].ids, (std::vector<std::string>{"plane1", "plane3"}));
  // SGBM has no confidence: all pixels; tri-sgm's confident ones only, of the same truth.
  EXPECT_FALSE(scores[0].sparse);
  EXPECT_TRUE(scores[1].sparse);
  EXPECT_EQ(scores[1].gt_pixels, 2 * 48 * 96);
  EXPECT_GT(scores[1].total.all.pixels, 0);
  EXPECT_LT(scores[1].total.all.pixels, scores[0].total.all.pixels);
}

TEST(Evaluation, RefusesSamplesWithNothingToScoreAndBadOptions) {
  const auto methods = classical_methods();
  EvaluationOptions o;
  o.maxdisp = 32;
  try {
    evaluate(Planes(1, /*truth_in_range=*/false), methods, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("plane0: no ground-truth pixel with 0 < d < 32"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(evaluate(Planes(0), methods, o), Error);
  o.stride = 0;
  EXPECT_THROW(evaluate(Planes(1), methods, o), Error);
  o.stride = 1;
  o.min_confidence = 2;
  EXPECT_THROW(evaluate(Planes(1), methods, o), Error);
}

}  // namespace
}  // namespace tristereo
