#include "classical/tri_sgm.h"

// tri-sgm's options and its pipeline: the matching cost (tri_sgm_cost.cpp: census, the intensity
// and gradient terms, the pair costs on one disparity axis), the aggregation along 8 paths
// (tri_sgm_aggregate.cpp: the reference and the fast kernel), the selection with its
// left-right check, the median and the speckle filter (tri_sgm_select.cpp).

#include <fmt/format.h>

#include "classical/weighted_median.h"
#include "core/error.h"
#include "core/image_limits.h"

namespace tristereo {

TriSgmViews parse_tri_sgm_views(const std::string& name) {
  if (name == "both") return TriSgmViews::kBoth;
  if (name == "wide") return TriSgmViews::kWide;
  if (name == "narrow") return TriSgmViews::kNarrow;
  throw Error("tri-sgm views '" + name + "': expected both, wide or narrow");
}

const char* tri_sgm_views_name(TriSgmViews views) {
  switch (views) {
    case TriSgmViews::kWide:
      return "wide";
    case TriSgmViews::kNarrow:
      return "narrow";
    default:
      return "both";
  }
}

TriSgmCost parse_tri_sgm_cost(const std::string& name) {
  if (name == "census") return TriSgmCost::kCensus;
  if (name == "learned") return TriSgmCost::kLearned;
  throw Error("tri-sgm cost '" + name + "': expected census or learned");
}

const char* tri_sgm_cost_name(TriSgmCost cost) {
  return cost == TriSgmCost::kLearned ? "learned" : "census";
}

void TriSgmOptions::validate() const {
  auto fail = [](const std::string& what) { throw Error("tri-sgm: " + what); };
  if (maxdisp < 2 || maxdisp > 1024) fail("maxdisp must be in 2..1024");
  if (!(ratio >= 1)) fail("the baseline ratio must be at least 1");
  if (cost == TriSgmCost::kLearned && !cost_network) fail("the learned cost needs its network");
  for (const double s : {learned_scale, pair_learned_scale}) {
    if (!(s > 0 && s <= 1000)) fail("learned_scale and pair_learned_scale must be in (0, 1000]");
  }
  for (const double w : {census_weight, pair_census_weight}) {
    if (!(w >= 0 && w <= 16)) fail("census_weight and pair_census_weight must be in [0, 16]");
  }
  if (p1 < 0 || p2 < p1 || p2 > 2000) fail("need 0 <= P1 <= P2 <= 2000");
  if (p2_gradient < 1) fail("p2_gradient must be positive");
  if (occlusion_penalty < 0) fail("the occlusion penalty must not be negative");
  if (!(intensity_weight >= 0 && intensity_weight <= 16))
    fail("intensity_weight must be in [0, 16]");
  if (intensity_cap < 1 || intensity_cap > 255) fail("intensity_cap must be in 1..255");
  if (!(gradient_weight >= 0 && gradient_weight <= 16)) fail("gradient_weight must be in [0, 16]");
  if (gradient_cap < 1 || gradient_cap > 255) fail("gradient_cap must be in 1..255");
  if (!(uniqueness >= 0 && uniqueness < 1)) fail("uniqueness must be in [0, 1)");
  if (speckle_window < 0 || !(speckle_range >= 0)) fail("speckle settings must not be negative");
  if (!(median_sigma == 0 || (median_sigma >= WeightedMedianOptions::kMinSigma &&
                              median_sigma <= WeightedMedianOptions::kMaxSigma))) {
    fail(fmt::format("median_sigma must be 0 (plain median) or in [{}, {}]",
                     WeightedMedianOptions::kMinSigma, WeightedMedianOptions::kMaxSigma));
  }
  if (!(median_span >= 0)) fail("median_span must not be negative");
  if (median_sigma == 0 && median != 0 && median != 3 && median != 5) {
    fail("median must be 0 (off), 3 or 5 for the plain median");
  }
  if (median_sigma > 0 && median != 0 && (median < 3 || median > 15 || median % 2 == 0)) {
    fail("median must be 0 (off) or odd in 3..15 for the weighted median");
  }
  if (threads < 1) fail("threads must be at least 1");
}

TriSgmResult tri_sgm(const cv::Mat& left, const cv::Mat& middle, const cv::Mat& right,
                     const TriSgmOptions& options) {
  check_image_side(left.cols, left.rows, "tri-sgm");
  TriSgmOptions o = options;
  // A stereo pair has no narrow view.
  if (middle.empty() || middle.data == right.data) o.views = TriSgmViews::kWide;
  const TriSgmImages im =
      tri_sgm_images(left, o.views == TriSgmViews::kWide ? cv::Mat() : middle, right);
  const Volume<uint8_t> cost = tri_sgm_cost(im, o);
  return tri_sgm_select(tri_sgm_aggregate(cost, im.left, o), im.left, o);
}

}  // namespace tristereo
