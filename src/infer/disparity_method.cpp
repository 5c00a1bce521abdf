#include "infer/disparity_method.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/clock.h"
#include "core/error.h"
#include "core/image_limits.h"
#include "core/threads.h"
#include "infer/cost_network_file.h"
#include "infer/memory_estimate.h"
#include "infer/sample_matcher.h"

namespace tristereo {

namespace {

// The largest ground-truth disparity of a sample.
double largest_true_disparity(const Sample& s) {
  if (!s.has_ground_truth()) {
    throw Error(s.id +
                ": a classical matcher's range from the ground truth, but the sample has "
                "none: give a range");
  }
  double lo = 0, hi = 0;
  cv::minMaxLoc(s.disparity.value, &lo, &hi, nullptr, nullptr, s.disparity.valid);
  return hi;
}

// A classical matcher compares each pixel with the ones up to its range to its left: on an image
// no wider than that, no pixel has a full range and every one comes out unknown. Its estimated
// peak is checked against the budget before it allocates, and kept in the times for -v.
void check_classical(const std::string& method, int range, double estimate, const Sample& s,
                     double max_memory_mb, PredictTimes* t) {
  check_image_side(s.left.cols, s.left.rows, s.id);
  if (range >= s.left.cols) {
    throw Error(fmt::format(
        "--method {} searches {} px of disparity, but the images are {} px wide: give a "
        "--maxdisp below the width",
        method, range, s.left.cols));
  }
  check_memory(estimate, memory_budget_bytes(max_memory_mb),
               fmt::format("--method {} on {}x{}", method, s.left.cols, s.left.rows),
               "give a lower --maxdisp or smaller images");
  if (t) t->memory_estimate = estimate;
}

// The wide-scale range a sample searches of the method's `full` one: its search limit where it
// has one (a stream's next frame).
int searched_range(const Sample& s, int full) {
  return s.search_limit > 0 ? std::min(full, s.search_limit) : full;
}

// The sample's rig ratio (the default rig's where it names none), checked.
double checked_rig_ratio(const Sample& s) {
  const double ratio = s.rig_ratio_or(kDefaultRigRatio);
  if (!classical_rig_ratio_in_range(ratio)) {
    throw Error(fmt::format("{}: the rig's ratio must be in [1/16, 16], got {}", s.id, ratio));
  }
  return ratio;
}

// OpenCV StereoSGBM on one pair, its holes filled along the rows.
class SgbmMethod : public DisparityMethod {
 public:
  explicit SgbmMethod(const MethodSettings& m)
      : DisparityMethod(MethodKind::kSgbm, std::string("sgbm_") + sgbm_pair_name(m.sgbm_pair),
                        std::string("SGBM ") + sgbm_pair_name(m.sgbm_pair) + " pair", m.range),
        settings_(m) {}
  cv::Mat predict(const Sample& s, PredictTimes* t, cv::Mat*) override {
    SgbmOptions o;
    o.pair = settings_.sgbm_pair;
    o.ratio = checked_rig_ratio(s);
    // A stereo pair's one pair is the wide one, whichever was asked for.
    const bool narrow = o.pair == SgbmPair::kNarrow && !s.binocular;
    if (s.multi_view())
      throw Error(s.id + ": SGBM matches one pair; a rig of K views runs tri-sgm");
    if (narrow && s.l_shaped()) {
      throw Error(s.id +
                  ": SGBM matches along rows: an L-shaped rig's pair for it is the wide "
                  "one (--sgbm-pair wide), or run tri-sgm on all three views");
    }
    const int full = classical_range(s, settings_.range);
    check_classical("sgbm", full, settings_.peak_bytes(s.left.size().area(), full), s,
                    settings_.max_memory_mb, t);
    const int wide = searched_range(s, full);
    o.num_disparities = classical_range(s, wide, narrow ? 1 / o.ratio : 1.0);
    const auto t0 = std::chrono::steady_clock::now();
    cv::Mat d = sgbm_disparity(s.left, s.narrow_view(), s.right, o);
    if (t) t->network = t->total = seconds_since(t0);
    return d;
  }

 private:
  const MethodSettings settings_;
};

// Multi-baseline SGM on the views settings.tri_sgm.views names, with its confidence.
class TriSgmMethod : public DisparityMethod {
 public:
  explicit TriSgmMethod(const MethodSettings& m)
      : DisparityMethod(MethodKind::kTriSgm, std::string("tri_sgm") + view_suffix(m.tri_sgm.views),
                        "tri-sgm", m.range),
        settings_(m) {}
  cv::Mat predict(const Sample& s, PredictTimes* t, cv::Mat* confidence) override {
    TriSgmOptions o = settings_.tri_sgm;
    o.ratio = checked_rig_ratio(s);
    const int full = classical_range(s, settings_.range);
    o.threads = tool_threads();
    // The whole range's memory, so that a stream that widens its range later still fits.
    std::vector<double> shares;
    for (const MatchedView& v : s.views) shares.push_back(v.share);
    check_classical("tri-sgm", full,
                    settings_.peak_bytes(s.left.size().area(), full,
                                         s.l_shaped() ? RigLayout::kLShaped : RigLayout::kInline,
                                         shares, o.ratio),
                    s, settings_.max_memory_mb, t);
    o.maxdisp = searched_range(s, full);
    const auto t0 = std::chrono::steady_clock::now();
    TriSgmResult r = tri_sgm_on(s, o);
    if (t) t->network = t->total = seconds_since(t0);
    if (confidence) *confidence = r.confidence;
    return r.disparity;
  }

 private:
  static std::string view_suffix(TriSgmViews v) {
    return v == TriSgmViews::kBoth ? "" : std::string("_") + tri_sgm_views_name(v);
  }
  const MethodSettings settings_;
};

}  // namespace

void MethodSettings::validate() const {
  if (!(range >= 0 && range <= 1024)) {
    throw Error(fmt::format("method: the range must be in [0, 1024] px, got {}", range));
  }
  if (!(max_memory_mb >= 0)) {
    throw Error(fmt::format("method: the memory budget must be >= 0 MB, got {}", max_memory_mb));
  }
  if (method == MethodKind::kTriSgm) tri_sgm.validate();
}

MethodSettings MethodSettings::loaded() const {
  MethodSettings m = *this;
  if (m.method == MethodKind::kTriSgm) m.tri_sgm = with_cost_network(m.tri_sgm, cost_model);
  return m;
}

double MethodSettings::peak_bytes(double pixels, int full, RigLayout layout,
                                  const std::vector<double>& shares, double ratio) const {
  if (method == MethodKind::kSgbm) return sgbm_peak_bytes(pixels, full);
  const bool learned = tri_sgm.cost == TriSgmCost::kLearned && tri_sgm.cost_network;
  const int channels = learned ? tri_sgm.cost_network->channels() : 0;
  if (!shares.empty()) return multi_view_peak_bytes(pixels, full, shares, channels);
  // An L-shaped rig's Right and Top through the multi-view matcher (tri_sgm_on).
  if (layout == RigLayout::kLShaped) {
    return multi_view_peak_bytes(pixels, full, {1.0, 1.0 / ratio}, channels);
  }
  return tri_sgm_peak_bytes(pixels, full, channels);
}

int classical_range(const Sample& sample, double range, double share) {
  if (range > 0) return static_cast<int>(std::ceil(range * share / 16)) * 16;
  return sgbm_num_disparities(largest_true_disparity(sample) * share);
}

int seeded_range(const cv::Mat& previous, int full) {
  CV_Assert(previous.type() == CV_32FC1);
  std::vector<float> known;
  known.reserve(previous.total());
  for (int y = 0; y < previous.rows; ++y) {
    const float* d = previous.ptr<float>(y);
    for (int x = 0; x < previous.cols; ++x) {
      if (d[x] > 0) known.push_back(d[x]);
    }
  }
  if (known.empty()) return full;
  const auto q = known.begin() + static_cast<std::ptrdiff_t>(0.995 * (known.size() - 1));
  std::nth_element(known.begin(), q, known.end());
  const int range = static_cast<int>(std::ceil((1.2 * *q + 8) / 16)) * 16;
  return std::clamp(range, std::min(32, full), full);
}

void StreamRangeSeed::limit(Sample& sample) const {
  // seeded_range without the method's range, which the method then applies (searched_range).
  sample.search_limit = previous_.empty() ? 0 : seeded_range(previous_, kUnlimited);
}

std::unique_ptr<DisparityMethod> make_disparity_method(
    const MethodSettings& settings,
    const std::function<std::unique_ptr<DisparityMethod>()>& network) {
  const MethodSettings m = settings.loaded();
  m.validate();
  switch (m.method) {
    case MethodKind::kNet:
      return network();
    case MethodKind::kSgbm:
      return std::make_unique<SgbmMethod>(m);
    case MethodKind::kTriSgm:
      break;
  }
  return std::make_unique<TriSgmMethod>(m);
}

std::vector<MethodSettings> eval_variants(const MethodSettings& settings, bool binocular) {
  if (!method_info(settings.method).eval_per_pair) return {settings};
  std::vector<MethodSettings> variants;
  if (settings.method == MethodKind::kSgbm) {
    for (SgbmPair pair : {SgbmPair::kWide, SgbmPair::kNarrow}) {
      variants.push_back(settings);
      variants.back().sgbm_pair = pair;
      if (binocular) break;  // a stereo pair's one pair is the wide one
    }
    return variants;
  }
  for (TriSgmViews views : {TriSgmViews::kBoth, TriSgmViews::kWide, TriSgmViews::kNarrow}) {
    variants.push_back(settings);
    variants.back().tri_sgm.views = views;
    if (binocular) break;  // a stereo pair's tri-sgm is its wide pair's
  }
  return variants;
}

}  // namespace tristereo
