#pragma once

// The one fill of a disparity map's holes that every method shares (SGBM, tri-sgm and the
// default pipeline's agreement step), so that a comparison of methods fills them the same way.

#include <opencv2/core.hpp>

namespace tristereo {

// Fills each hole (value <= 0) of `disparity` (CV_32FC1) along its row with the background: a run
// of holes between two kept values takes the smaller of the two (the farther surface: a hole
// beside a depth edge is an occlusion or the matcher's fattened foreground, rarely the nearer
// surface), a run at a row's start or end its one neighbour; a row without kept values stays 0.
// (On the 13 training sets, tri-sgm's triples: EPE 1.394 -> 1.208 px against the left
// neighbour's value everywhere, docs/training.md, "tri-sgm's holes by the background".)
void fill_holes_with_background(cv::Mat& disparity);

}  // namespace tristereo
