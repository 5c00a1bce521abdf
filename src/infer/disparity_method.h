#pragma once

// One seam for every way the tool turns a sample's views into a disparity: the network (a
// Predictor, infer/network_method.h), OpenCV's StereoSGBM and tri-sgm. `infer`, `eval`, `bench`,
// the node and Python make a method here from one settings struct (its kind:
// infer/method_registry.h); what each method needs besides (the network's weights) is handed in, so
// that this layer knows no command line.

#include <functional>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "classical/sgbm.h"
#include "classical/tri_sgm.h"
#include "core/rig.h"
#include "data/sample.h"
#include "infer/method_registry.h"
#include "infer/predict_times.h"

namespace tristereo {

// The method `infer`, the ROS node and the demo run unless told: tri-sgm on the learned cost
// (infer/cost_network_file.h, kDefaultTriSgmCost). Under cross-validation by scene over the 17
// Middlebury sets it beat census tri-sgm as triples and as pairs; the network checked by tri-sgm
// could not be cross-validated (its weights trained on 13 of the sets and its checks were chosen on
// the other four), and on real scenes none of this was made on it lost to tri-sgm, 18 times slower
// (docs/pipeline.md).
inline constexpr MethodKind kDefaultMethod = MethodKind::kTriSgm;

// What a method is asked for: which one (infer/method_registry.h), and its settings.
struct MethodSettings {
  MethodKind method = kDefaultMethod;
  // The classical methods' search on the wide scale: [0, range) px (rounded up to 16); 0: from
  // each sample's ground truth (the next multiple of 16 above 1.1 times its largest disparity, the
  // baseline's settings in every accuracy table).
  double range = 0;
  SgbmPair sgbm_pair = SgbmPair::kNarrow;
  TriSgmOptions tri_sgm;  // views, fill and penalties; its ratio, maxdisp and threads set from here
  // The learned cost's network where tri_sgm holds none: "bundled" or a file (read by loaded()).
  std::string cost_model = "bundled";
  double max_memory_mb = 0;  // classical methods' budget (memory_budget_bytes); the network's is
                             // its PredictorSettings'

  void validate() const;  // throws Error naming the bad field
  // These settings with tri-sgm's learned cost's network read from cost_model where it needs one
  // and holds none.
  MethodSettings loaded() const;
  // A classical method's estimated peak (infer/memory_estimate.h) on `pixels` at a wide-scale
  // `range`: tri-sgm's with its learned cost's features where it has one, an L-shaped rig's with
  // its vertical pair's costs (at the rig's `ratio`), a rig of K views' with every view's (their
  // `shares`).
  double peak_bytes(double pixels, int range, RigLayout layout = RigLayout::kInline,
                    const std::vector<double>& shares = {}, double ratio = kDefaultRigRatio) const;
};

// The rig ratios the classical methods match at: an L-shaped rig's Top may stand farther than
// Right, so below 1 too. Checked where a call's ratio meets a method.
inline bool classical_rig_ratio_in_range(double ratio) { return ratio >= 1.0 / 16 && ratio <= 16; }

// A method object holds its settings and nothing that a call changes: the rig and the search of
// each call come with the sample (Sample::rig_ratio, Sample::search_limit), so one object serves
// several threads and rigs at once.
class DisparityMethod {
 public:
  DisparityMethod(MethodKind kind, std::string name, std::string label, double maxdisp)
      : kind_(kind), name_(std::move(name)), label_(std::move(label)), maxdisp_(maxdisp) {}
  virtual ~DisparityMethod() = default;

  // The Left view's disparity (CV_32FC1, wide-scale px, 0 = unknown); its confidence into
  // `confidence` where not null and has_confidence(); stage times and the estimated peak memory
  // into `times` where not null.
  virtual cv::Mat predict(const Sample& sample, PredictTimes* times, cv::Mat* confidence) = 0;

  MethodKind kind() const { return kind_; }            // what it is: method_info(kind())
  const std::string& name() const { return name_; }    // short: net, sgbm_narrow, tri_sgm_wide
  const std::string& label() const { return label_; }  // for people: "SGBM narrow pair"
  double maxdisp() const { return maxdisp_; }          // the range searched; 0: each sample's own
  bool has_confidence() const { return method_info(kind_).has_confidence; }

 private:
  MethodKind kind_;
  std::string name_, label_;
  double maxdisp_;
};

// The method settings.method names: net from `network` (called only then: network_method in
// infer/network_method.h; this layer does not link LibTorch), sgbm on settings.sgbm_pair, tri-sgm
// on settings.tri_sgm.views (on tool_threads() threads).
std::unique_ptr<DisparityMethod> make_disparity_method(
    const MethodSettings& settings,
    const std::function<std::unique_ptr<DisparityMethod>()>& network);

// What eval compares of a method: where method_info says so, each of its pairs too (SGBM on the
// wide and the narrow pair; tri-sgm on the triple, the wide and the narrow pair), for a stereo
// pair (`binocular`) its one pair; otherwise the method as it is.
std::vector<MethodSettings> eval_variants(const MethodSettings& settings, bool binocular);

// The search range of a classical method on `sample`: settings' range rounded up to 16, or
// (range 0) from its ground truth; `share` scales the range to the matched pair (1 / ratio for
// the narrow pair).
int classical_range(const Sample& sample, double range, double share = 1.0);

// The range a stream's next frame searches after `previous` (its disparities, 0 = unknown): 1.2
// times their 99.5th percentile plus 8 px, rounded up to 16, at least 32 and at most `full`;
// `full` where `previous` holds no disparity. A scene that comes nearer than the range piles its
// disparities at the range's end, and the next frame's range is wider.
int seeded_range(const cv::Mat& previous, int full);

// A stream's search range (infer --seed-range, eval --sequence --seed-range): each classical
// search after the first covers what the previous frame needed (seeded_range), not the whole
// range. The stream keeps it, not the method: `limit` sets a frame's Sample::search_limit before
// the method runs, `remember` takes the disparity it gave.
class StreamRangeSeed {
 public:
  void limit(Sample& sample) const;
  void remember(const cv::Mat& disparity) { previous_ = disparity.clone(); }

 private:
  static constexpr int kUnlimited = 1 << 20;
  cv::Mat previous_;  // the last frame's disparity
};

}  // namespace tristereo
