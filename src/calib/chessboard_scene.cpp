#include "calib/chessboard_scene.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace tristereo {

std::vector<cv::Point3f> ChessboardSpec::corners() const {
  std::vector<cv::Point3f> out;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      out.emplace_back(static_cast<float>(i * square), static_cast<float>(j * square), 0.f);
    }
  }
  return out;
}

ChessboardRenderer::ChessboardRenderer(const PinholeCamera& camera, int supersample)
    : camera_(camera), supersample_(supersample) {
  if (supersample < 1) throw Error("ChessboardRenderer: supersample must be at least 1");
  // The sample positions depend on the camera only: undistort them once for every pose.
  const int s = supersample;
  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<size_t>(camera.size.area()) * s * s);
  for (int y = 0; y < camera.size.height; ++y) {
    for (int x = 0; x < camera.size.width; ++x) {
      for (int k = 0; k < s * s; ++k) {
        pixels.emplace_back(x - 0.5f + (k % s + 0.5f) / s, y - 0.5f + (k / s + 0.5f) / s);
      }
    }
  }
  // Exact inversion of the distortion (the iterative default stops early on strong lenses).
  cv::undistortPoints(pixels, rays_, camera.K, camera.distortion, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-9));
}

cv::Mat ChessboardRenderer::render(const ChessboardSpec& board, const BoardPose& pose) const {
  const double s = board.square, margin = 0.8 * s;
  const double x0 = -s, x1 = board.cols * s, y0 = -s, y1 = board.rows * s;
  return render_plane(pose, [&](double bx, double by) {
    if (bx >= x0 && bx < x1 && by >= y0 && by < y1) {
      const int parity = static_cast<int>(std::floor(bx / s) + std::floor(by / s)) & 1;
      return parity ? 0.95 : 0.05;
    }
    const bool in_margin =
        bx >= x0 - margin && bx < x1 + margin && by >= y0 - margin && by < y1 + margin;
    return in_margin ? 0.95 : 0.4;  // white margin, grey background
  });
}

cv::Mat ChessboardRenderer::render_plane(const BoardPose& pose, const PlaneTexture& texture,
                                         double background) const {
  const cv::Size size = camera_.size;
  const int ss = supersample_ * supersample_;
  // A ray from the camera centre, in the board's frame: origin o + lambda * d hits z = 0.
  const cv::Matx33d to_board = pose.R.t() * camera_.R.t();
  const cv::Vec3d origin = pose.R.t() * (camera_.centre() - pose.t);
  cv::Mat out(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    uint8_t* row = out.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      double sum = 0;
      for (int k = 0; k < ss; ++k) {
        const cv::Point2f& r = rays_[(static_cast<size_t>(y) * size.width + x) * ss + k];
        const cv::Vec3d d = to_board * cv::Vec3d(r.x, r.y, 1.0);
        double value = background;
        if (std::abs(d[2]) > 1e-12) {
          const double lambda = -origin[2] / d[2];
          if (lambda > 0) value = texture(origin[0] + lambda * d[0], origin[1] + lambda * d[1]);
        }
        sum += value;
      }
      row[x] = cv::saturate_cast<uint8_t>(255.0 * sum / ss);
    }
  }
  return out;
}

std::vector<cv::Point2f> project_corners(const PinholeCamera& camera, const ChessboardSpec& board,
                                         const BoardPose& pose) {
  // Board -> camera: R_c (R_b X + t_b) + t_c.
  const cv::Matx33d R = camera.R * pose.R;
  const cv::Vec3d t = camera.R * pose.t + camera.t;
  cv::Mat rvec;
  cv::Rodrigues(cv::Mat(R), rvec);
  std::vector<cv::Point2f> out;
  cv::projectPoints(board.corners(), rvec, cv::Mat(t), camera.K, camera.distortion, out);
  return out;
}

}  // namespace tristereo
