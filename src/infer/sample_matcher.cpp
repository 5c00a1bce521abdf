#include "infer/sample_matcher.h"

#include <vector>

#include "classical/multi_view.h"

namespace tristereo {

TriSgmResult tri_sgm_on(const Sample& s, const TriSgmOptions& o) {
  if (s.multi_view()) return multi_view_sgm(s.left, s.views, o);
  if (!s.l_shaped()) return tri_sgm(s.left, s.narrow_view(), s.right, o);
  // Top above Left sees its pixel d / ratio further down: a negative vertical share.
  std::vector<MatchedView> views;
  if (o.views != TriSgmViews::kNarrow) views.push_back({s.right, ViewAxis::kHorizontal, 1.0});
  if (o.views != TriSgmViews::kWide) views.push_back({s.top, ViewAxis::kVertical, -1.0 / o.ratio});
  return multi_view_sgm(s.left, views, o);
}

}  // namespace tristereo
