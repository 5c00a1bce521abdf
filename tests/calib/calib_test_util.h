#pragma once

// A rendered trinocular rig with known cameras and chessboard views, for the calibration tests.

#include <vector>

#include <opencv2/calib3d.hpp>

#include "calib/chessboard_scene.h"

namespace tristereo::testing {

// Camera k at `centre` (Left's frame), rotated by the Rodrigues vector `rotation`.
inline PinholeCamera rig_camera(cv::Size size, double fx, double fy, double cx, double cy,
                                cv::Vec<double, 5> distortion, cv::Vec3d centre,
                                cv::Vec3d rotation) {
  PinholeCamera c;
  c.size = size;
  c.K = cv::Matx33d(fx, 0, cx, 0, fy, cy, 0, 0, 1);
  c.distortion = distortion;
  cv::Mat R;
  cv::Rodrigues(cv::Mat(rotation), R);
  c.R = cv::Matx33d(R);
  c.t = -(c.R * centre);
  return c;
}

// Three cameras with slightly different intrinsics and distortion, small rotations and offsets
// from a perfect line (a few tenths of a millimetre: a manufactured rig), Middle 0.10 m and
// Right `right_x` m to the Left's right.
inline std::vector<PinholeCamera> rendered_rig(double right_x = 0.20, double right_y = -0.0002) {
  const cv::Size size(480, 360);
  return {
      rig_camera(size, 450, 452, 242, 178, {-0.12, 0.05, 0.001, -0.0005, 0}, {0, 0, 0}, {0, 0, 0}),
      rig_camera(size, 446, 447, 238, 183, {-0.10, 0.03, -0.0008, 0.0006, 0},
                 {0.10, 0.0003, -0.0002}, {0.01, -0.015, 0.005}),
      rig_camera(size, 454, 455, 245, 176, {-0.14, 0.07, 0.0005, 0.0004, 0},
                 {right_x, right_y, 0.0003}, {-0.008, 0.012, -0.006})};
}

// Left, Top `top_y` m above it (negative y: up) and Right 0.20 m to its right, with the small
// rotations and offsets of rendered_rig: an L-shaped trinocular head.
inline std::vector<PinholeCamera> l_shaped_rig(double top_y = -0.10, double top_x = 0.0003) {
  const cv::Size size(480, 360);
  return {
      rig_camera(size, 450, 452, 242, 178, {-0.12, 0.05, 0.001, -0.0005, 0}, {0, 0, 0}, {0, 0, 0}),
      rig_camera(size, 446, 447, 238, 183, {-0.10, 0.03, -0.0008, 0.0006, 0},
                 {top_x, top_y, -0.0002}, {0.01, -0.015, 0.005}),
      rig_camera(size, 454, 455, 245, 176, {-0.14, 0.07, 0.0005, 0.0004, 0},
                 {0.20, -0.0002, 0.0003}, {-0.008, 0.012, -0.006})};
}

// `count` board poses that every camera sees whole, with a margin (deterministic in `seed`).
inline std::vector<BoardPose> board_poses(const std::vector<PinholeCamera>& cams,
                                          const ChessboardSpec& board, int count, uint64_t seed) {
  cv::RNG rng(seed);
  std::vector<BoardPose> poses;
  const cv::Vec3d middle(0.5 * board.square * (board.cols - 1),
                         0.5 * board.square * (board.rows - 1), 0);
  while (static_cast<int>(poses.size()) < count) {
    const cv::Vec3d rotation(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5),
                             rng.uniform(-0.25, 0.25));
    const cv::Vec3d centre(rng.uniform(0.0, 0.2), rng.uniform(-0.1, 0.1), rng.uniform(0.6, 1.1));
    cv::Mat R;
    cv::Rodrigues(cv::Mat(rotation), R);
    BoardPose p;
    p.R = cv::Matx33d(R);
    p.t = centre - p.R * middle;
    bool inside = true;
    for (const PinholeCamera& c : cams) {
      for (const cv::Point2f& q : project_corners(c, board, p)) {
        const float m = 1.5f * static_cast<float>(board.square * c.K(0, 0) / centre[2]);
        inside = inside && q.x > m && q.y > m && q.x < c.size.width - m && q.y < c.size.height - m;
      }
    }
    if (inside) poses.push_back(p);
  }
  return poses;
}

}  // namespace tristereo::testing
