#pragma once

// The one fill of a disparity map's holes that every method shares (SGBM, tri-sgm and the
// default pipeline's agreement step), so that a comparison of methods fills them the same way.

#include <algorithm>

#include <opencv2/core.hpp>

namespace tristereo {

// Fills each hole (value <= 0) of `disparity` (CV_32FC1) along its row with the background: a run
// of holes between two kept values takes the smaller of the two (the farther surface: a hole
// beside a depth edge is more often an occlusion or the matcher's fattened foreground than the
// nearer surface; glass on a near object is the exception), a run at a row's start or end its one
// neighbour; a row without kept values stays 0.
// (On the 13 training sets, tri-sgm's triples: EPE 1.394 -> 1.208 px against the left
// neighbour's value everywhere; docs/training.md, "The network as tri-sgm's check, and holes by
// the background".)
void fill_holes_with_background(cv::Mat& disparity);

// The value a hole takes between its nearest kept values `left` and `right` along the row (<= 0:
// none): the smaller where both are kept, else the one kept, else 0.
inline float background_between(float left, float right) {
  const float value = left > 0 && right > 0 ? std::min(left, right) : std::max(left, right);
  return value > 0 ? value : 0.0f;
}

}  // namespace tristereo
