#pragma once

// tri-sgm over any number of views (Okutomi & Kanade's multi-baseline stereo, generalised to
// both image axes): each view lies on the horizontal or the vertical line through the reference
// camera at its own baseline, and all are matched on one disparity axis, the reference's. A
// vertical view's pair is matched along columns (its descriptors transposed in, its costs
// transposed out), a view left of (or above) the reference along the mirrored row, as the paper
// rotates the vertical pair's features by 90 degrees. The pair costs are those of tri-sgm
// (census or the learned cost, the gradient term along the pair's axis), interpolated onto the
// reference's disparities, and combined by the occlusion-aware rule below; the aggregation,
// selection and filters are tri-sgm's. Three views in a line (R at share 1, M at 1 / r) give
// tri_sgm's cost exactly.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "classical/tri_sgm.h"

namespace tristereo {

enum class ViewAxis { kHorizontal, kVertical };
// "horizontal" | "vertical"; throws Error naming the value otherwise.
ViewAxis parse_view_axis(const std::string& name);
const char* view_axis_name(ViewAxis axis);

// One view matched against the reference: the reference pixel p with disparity d (on the
// reference's scale, in px) is seen at p - share * d along `axis`. share = b_view / b_ref with a
// sign: > 0 for a view right of (below) the reference, < 0 left of (above) it. A camera above the
// reference (image y grows downwards) has a negative vertical share.
struct MatchedView {
  cv::Mat image;  // the reference's size; RGB float [0, 1], or 8-bit grey
  ViewAxis axis = ViewAxis::kHorizontal;
  double share = 1.0;
};

// Throws Error naming the view (by index) that cannot be matched: an empty image or one of
// another size than `size`, a share that is zero, not finite or beyond +-64, two views at one
// place; and none at all.
void check_matched_views(const std::vector<MatchedView>& views, cv::Size size);

// The occlusion-aware rule for m pair costs (each 0..63, or >= 1000 where the view's pixel leaves
// its image) at one pixel and disparity: the best k of them, for any k from 1 to m, averaged
// (times 2: the 0..126 scale), each view left out costing 2 * penalty / m; the least such, at
// most 126. m = 2 is tri-sgm's rule (combine_pair_costs), m = 1 twice the one cost. Keeping at
// least half the views lost on the 13 training sets where every view lies on one side of the
// reference (views 1, 2, 3, 5 of Middlebury: 2.211 px / 5.17 % against 0.947 / 3.15; a pixel
// that the nearest view alone sees; docs/multi_view.md).
int combine_view_costs(std::vector<int> costs, int occlusion_penalty);

// The views on the two axes at one pixel: each axis's views combined by combine_view_costs, then
// the two axes' costs over d (each 0..126, or -1 where no view of the axis sees the pixel at that
// disparity) into the pixel's cost over d. Where the vertical views see the pixel at the
// horizontal ones' best disparity (their first least cost), the two axes averaged, rounded half
// up (126 where either is -1, as where a single pair's view leaves its image); where they do not
// (the rows near the edge that the Top view's shift leaves: the floor and the road, at the
// largest disparities), the horizontal axis alone at every d, so that one pixel's costs keep one
// scale. A view is left out only for views on its own axis: a pair that cannot match the
// structure along its axis (a horizontal edge for a horizontal pair) costs little at every
// disparity, and letting it stand in for the other axis at single disparities hid the other's
// answer (rendered L-shaped scenes, docs/multi_view.md).
std::vector<int> combine_axis_costs(const std::vector<int>& horizontal,
                                    const std::vector<int>& vertical);

// The matching cost over d = 0 .. options.maxdisp - 1 (0..126) of the grey 8-bit reference and
// views; the learned cost's and census's weights are the pair's where one view is matched, the
// triple's otherwise (TriSgmOptions::scale_for). options.views and options.ratio are not used.
Volume<uint8_t> multi_view_cost(const cv::Mat& reference, const std::vector<MatchedView>& views,
                                const TriSgmOptions& options);

// The whole matcher on the reference (RGB float [0, 1] or grey) and its views: cost,
// aggregation, selection with the left-right check against the nearest view right of the
// reference (the problem is transposed when no view is horizontal, mirrored when none lies to
// the right), filters. Disparities on the reference's scale.
TriSgmResult multi_view_sgm(const cv::Mat& reference, const std::vector<MatchedView>& views,
                            const TriSgmOptions& options);

}  // namespace tristereo
