#include "data/proxy_labels.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "data/synthetic/generator.h"

namespace tristereo {
namespace {

Sample rendered(int64_t index) {
  SynthOptions o;
  o.height = 96;
  o.width = 192;
  o.family = "street";  // natural texture (the objects family's stripes fool any matcher)
  o.seed = 21;
  return render_synthetic_sample(o, index, 2).sample;
}

struct LabelQuality {
  double density = 0;  // labelled share of the pixels with ground truth
  double epe = 0;      // mean |label - truth| over labelled pixels with ground truth
  double bad = 0;      // share of those off by more than 3 px
};

LabelQuality quality(const DisparityMap& labels, const DisparityMap& truth) {
  LabelQuality q;
  int64_t truths = 0, both = 0, bad = 0;
  double sum = 0;
  for (int y = 0; y < truth.value.rows; ++y) {
    for (int x = 0; x < truth.value.cols; ++x) {
      if (!truth.valid.at<uint8_t>(y, x)) continue;
      ++truths;
      if (!labels.valid.at<uint8_t>(y, x)) continue;
      ++both;
      const double e = std::abs(labels.value.at<float>(y, x) - truth.value.at<float>(y, x));
      sum += e;
      bad += e > 3;
    }
  }
  q.density = double(both) / std::max<int64_t>(truths, 1);
  q.epe = sum / std::max<int64_t>(both, 1);
  q.bad = double(bad) / std::max<int64_t>(both, 1);
  return q;
}

TEST(ProxyLabels, ConfidentPixelsOfARenderedTripleAgreeWithItsGroundTruth) {
  ProxyLabelOptions o;
  o.maxdisp = 96;
  for (int64_t index : {0, 1}) {
    const Sample s = rendered(index);
    o.min_confidence = 0.1;
    const LabelQuality loose = quality(proxy_labels(s, o), s.disparity);
    o.min_confidence = 0.6;
    const LabelQuality strict = quality(proxy_labels(s, o), s.disparity);
    SCOPED_TRACE(::testing::Message() << "sample " << index << ": loose " << loose.density << " "
                                      << loose.epe << " " << loose.bad << ", strict "
                                      << strict.density << " " << strict.epe << " " << strict.bad);
    // Measured 0.54 / 0.57 px / 1.1 % and 0.34 / 1.27 px / 4.9 % at 0.1 with linear
    // interpolation of the narrow pair; sample 1 0.39 / 1.62 px / 5.5 % with cubic.
    EXPECT_GT(loose.density, 0.25);
    EXPECT_LT(loose.epe, 2.0);
    EXPECT_LT(loose.bad, 0.08);
    // A higher threshold keeps fewer pixels, and better ones.
    EXPECT_LT(strict.density, loose.density);
    EXPECT_LT(strict.epe, loose.epe);
    EXPECT_LE(strict.bad, loose.bad);
  }
}

TEST(ProxyLabels, LabelsAreTheMatchersDisparityWhereConfidentAndNothingElse) {
  const Sample s = rendered(2);
  ProxyLabelOptions o;
  o.maxdisp = 96;
  const DisparityMap m = proxy_labels(s, o);
  ASSERT_EQ(m.value.type(), CV_32FC1);
  ASSERT_EQ(m.valid.type(), CV_8UC1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(m.valid, &lo, &hi);
  EXPECT_EQ(hi, 1);  // 1 = label, as the readers mark ground truth
  EXPECT_EQ(cv::countNonZero((m.valid == 0) & (m.value != 0)), 0);
  EXPECT_EQ(cv::countNonZero((m.valid != 0) & (m.value <= 0)), 0);
}

// Two samples, one with ground truth and one without.
class TwoSamples : public Dataset {
 public:
  size_t size() const override { return 2; }
  std::string kind() const override { return "two"; }
  Sample get(size_t i) const override {
    ++reads;
    Sample s = rendered(3);
    s.id = "s" + std::to_string(i);
    if (i == 1) s.disparity = {};
    return s;
  }
  mutable int reads = 0;
};

TEST(ProxyLabels, TheDatasetLabelsOnlySamplesWithoutGroundTruthAndKeepsTheLabels) {
  auto base = std::make_unique<TwoSamples>();
  const Sample truth = base->get(0);
  ProxyLabelOptions o;
  o.maxdisp = 96;
  auto data = make_proxy_labelled_dataset(std::move(base), o);
  ASSERT_EQ(data->size(), 2u);
  const Sample a = data->get(0);
  EXPECT_EQ(cv::norm(a.disparity.value, truth.disparity.value, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.disparity.valid, truth.disparity.valid, cv::NORM_INF), 0);
  const Sample b = data->get(1), again = data->get(1);
  ASSERT_TRUE(b.has_ground_truth());
  EXPECT_EQ(cv::norm(b.disparity.value, proxy_labels(truth, o).value, cv::NORM_INF), 0);
  EXPECT_EQ(b.disparity.value.data, again.disparity.value.data);  // computed once, kept
}

TEST(ProxyLabels, BadOptionsAreRefused) {
  ProxyLabelOptions o;
  o.min_confidence = 1.5;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.ratio = 0.5;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.maxdisp = 0;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.p1 = -1;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.uniqueness = 1;
  EXPECT_THROW(o.validate(), Error);
}

}  // namespace
}  // namespace tristereo
