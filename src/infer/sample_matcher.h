#pragma once

// tri-sgm on a sample's views as its rig stands: the in-line triple (or a stereo pair's one pair),
// an L-shaped rig's Right on the row and Top on the column, or a rig of K views (Sample::views;
// classical/multi_view.h). The one place the layout decides how the classical matcher sees a
// sample.

#include "classical/tri_sgm.h"
#include "data/sample.h"

namespace tristereo {

// options.views names the pairs (both; wide: L-R; narrow: L-M or L-T), options.ratio the second
// pair's baseline b_LR / b_LM or b_LR / b_LT; a rig of K views matches all its views.
TriSgmResult tri_sgm_on(const Sample& sample, const TriSgmOptions& options);

}  // namespace tristereo
