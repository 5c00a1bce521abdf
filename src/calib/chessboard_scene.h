#pragma once

// Chessboards seen by cameras whose every parameter is known: rendered calibration images, the
// truth that `calibrate` is tested against (intrinsics, radial distortion, the rig's poses).

#include <functional>
#include <vector>

#include <opencv2/core.hpp>

namespace tristereo {

// A pinhole camera with OpenCV's distortion model (k1, k2, p1, p2, k3); a world point X is at
// R * X + t in the camera's frame (the world is the Left camera's frame).
struct PinholeCamera {
  cv::Size size;
  cv::Matx33d K = cv::Matx33d::eye();
  cv::Vec<double, 5> distortion = {0, 0, 0, 0, 0};
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d t = {0, 0, 0};

  cv::Vec3d centre() const { return -(R.t() * t); }  // in world coordinates
};

// `cols` x `rows` inner corners (choose one odd and one even count, so that the corner order is
// unambiguous), squares of `square` metres, a white margin around the squares.
struct ChessboardSpec {
  int cols = 9, rows = 6;
  double square = 0.03;

  // The inner corners on the board plane (z = 0), row by row, as findChessboardCorners orders
  // them for an upright board.
  std::vector<cv::Point3f> corners() const;
};

// A board pose: a board point X_b is at R * X_b + t in the world.
struct BoardPose {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d t = {0, 0, 1};
};

// A plane's brightness in [0, 1] at board coordinates (x, y) in metres.
using PlaneTexture = std::function<double(double x, double y)>;

// Renders what `camera` sees of the board (8-bit grey; white margin, a grey background), each
// pixel the mean of supersample^2 rays through its area, each ray undistorted exactly.
class ChessboardRenderer {
 public:
  ChessboardRenderer(const PinholeCamera& camera, int supersample = 3);
  cv::Mat render(const ChessboardSpec& board, const BoardPose& pose) const;
  // Any textured plane (the board's z = 0 at `pose`) through the same lens: scenes of known
  // depth; rays that miss it (behind the camera, parallel) see `background`.
  cv::Mat render_plane(const BoardPose& pose, const PlaneTexture& texture,
                       double background = 0.4) const;

 private:
  PinholeCamera camera_;
  int supersample_;
  std::vector<cv::Point2f> rays_;  // normalised image coordinates of every sample, row-major
};

// Where the board's inner corners appear in `camera` (distortion applied), for checks.
std::vector<cv::Point2f> project_corners(const PinholeCamera& camera, const ChessboardSpec& board,
                                         const BoardPose& pose);

}  // namespace tristereo
