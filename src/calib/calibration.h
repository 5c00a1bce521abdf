#pragma once

// A trinocular rig from chessboard images: each camera's intrinsics and distortion, the poses of
// Middle (or an L-shaped rig's Top) and Right relative to Left, and the rectification of all three
// (one rectified frame and one intrinsic matrix for the three), so that the network's input is
// views aligned along their baselines whose disparities keep the ratio of the baselines: in line,
// three row-aligned views; L-shaped, Left and Right on rows and Left and Top on columns.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/rig.h"

namespace tristereo {

struct CalibrationOptions {
  cv::Size board{9, 6};  // inner corners: columns x rows
  double square = 0.03;  // metres
  int min_views = 5;     // boards seen by all three cameras
  // kLShaped: the second camera is Top, above Left, rather than Middle between Left and Right.
  RigLayout layout = RigLayout::kInline;
  // Largest angle (degrees) by which the rig departs from its model: in line, between the
  // Left->Middle and Left->Right directions; L-shaped, between Left->Top and Left->Right and a
  // right angle. Beyond it the rig cannot be rectified into its layout.
  double max_collinearity_degrees = 3.0;

  void validate() const;  // throws Error naming the bad field
};

// View 1 is Middle in line and Top on an L-shaped rig: its K, D, R, P, and R12, T12.
struct TrinocularCalibration {
  cv::Size image_size;
  RigLayout layout = RigLayout::kInline;
  cv::Mat K[3], D[3];          // Left, Middle (Top), Right intrinsics (3x3) and distortion (1x5)
  cv::Mat R12, T12, R13, T13;  // X_M = R12 X_L + T12, X_R = R13 X_L + T13 (metres)
  // Rectification rotations and projections (P_R = [f 0 cx -f b_LR; ...], an L-shaped rig's
  // P_T = [f 0 cx 0; 0 f cy f b_LT; 0 0 1 0]); disparity -> depth.
  cv::Mat R[3], P[3], Q;
  double ratio = 0;                  // rectified b_LR / b_LM (b_LR / b_LT)
  double camera_rms[3] = {0, 0, 0};  // reprojection RMS of each camera's calibration, px
  double stereo_rms[2] = {0, 0};     // of the L-M and L-R stereo calibrations, px
  int views = 0;                     // boards used (seen by all three)

  // The rectified rig: shared focal length and principal point, baselines in metres.
  RigGeometry rig() const;
};

// Which image triples were used and why the others were not, and how well the rectified views
// agree: the disparity of every used corner across its pair's epipolar lines, px: vertical
// between Left and the views on its rows (Middle and Right; an L-shaped rig's Right), horizontal
// between Left and an L-shaped rig's Top.
struct CalibrationReport {
  std::vector<int> used;
  std::vector<std::pair<int, std::string>> rejected;  // triple index, reason
  double vertical_median = 0, vertical_p95 = 0;
  double column_median = 0, column_p95 = 0;  // L-shaped only
  double angle_degrees = 0;  // between the Left->Middle (Left->Top) and Left->Right directions
  // What rectification cannot remove of the second view's position: Middle's distance from the
  // line through Left and Right; Top's from the vertical through Left (along L->R and depth).
  double middle_off_line_m = 0;
};

// Finds the board in every triple (grey or colour images of one size), calibrates each camera,
// both pairs with the intrinsics fixed, and rectifies the three: in line, the wide pair by
// cv::stereoRectify (zero disparity at infinity, no invalid pixels in L and R), Middle rotated
// into the same frame with the same intrinsics; L-shaped (`middle` holds Top's images), one
// rotation with x along Left->Right and y along the part of Left->Top orthogonal to it, one
// intrinsic matrix for the three. Throws Error with the reason for fewer than `min_views` usable
// triples, images of different sizes, and rigs that are not close to their layout (not
// collinear, Right not beyond Middle; Top not at a right angle to Right, or below Left).
TrinocularCalibration calibrate_trinocular(const std::vector<cv::Mat>& left,
                                           const std::vector<cv::Mat>& middle,
                                           const std::vector<cv::Mat>& right,
                                           const CalibrationOptions& options,
                                           CalibrationReport* report = nullptr);

// OpenCV FileStorage YAML (JSON where `path` ends in .json): image_width, image_height, layout
// (inline or l-shaped; a file without it is in line), K1 D1 K2 D2 K3 D3, R12 T12 R13 T13, R1 R2
// R3, P1 P2 P3, Q, ratio, rms_camera1..3, rms_stereo_12, rms_stereo_13, views.
void write_calibration(const std::string& path, const TrinocularCalibration& calibration);
// Throws Error naming the file and the missing or malformed entry, or a value that makes no
// sense (validate_calibration).
TrinocularCalibration read_calibration(const std::string& path);
// The same on a calibration's text: the YAML or JSON that OpenCV's FileStorage writes, read by
// calibration_file.h; `path` names it in errors.
TrinocularCalibration parse_calibration(const std::string& text, const std::string& path);

// Throws Error naming `origin` and the entry where the calibration makes no sense: an image side
// outside [1, kMaxImageSide], a focal length that is not positive or over 1e6 px, a principal
// point outside the image, a rotation that is not orthonormal with determinant 1, a baseline
// outside 0.1 mm .. 1 km, a ratio that its projections do not give.
void validate_calibration(const TrinocularCalibration& calibration, const std::string& origin);

// One camera's part of a rectification, as a ROS camera_info holds it: the raw camera's
// intrinsics K (3x3) and distortion D (4 to 14 coefficients, or none), the rotation R (3x3) into
// the rectified frame and the rectified projection P (3x4).
struct ViewRectification {
  cv::Mat K, D, R, P;
};

// Precomputed maps that take raw views to the rectified frame of the calibration.
class Rectifier {
 public:
  explicit Rectifier(const TrinocularCalibration& calibration);
  // From each view's model (Left, Middle, Right) for images of `size`. Throws Error naming
  // `origin` and the view's entry where one makes no sense, as validate_calibration checks it.
  Rectifier(cv::Size size, const ViewRectification (&views)[3], const std::string& origin);
  // view: 0 Left, 1 Middle (an L-shaped rig's Top), 2 Right; an image of the calibration's size.
  cv::Mat rectify(const cv::Mat& image, int view) const;
  cv::Size size() const { return size_; }
  RigLayout layout() const { return layout_; }

 private:
  cv::Size size_;
  RigLayout layout_ = RigLayout::kInline;
  cv::Mat map_x_[3], map_y_[3];
};

// The rectified position of corners seen in `view` (undistorted, rotated, projected by P).
std::vector<cv::Point2f> rectify_points(const TrinocularCalibration& calibration,
                                        const std::vector<cv::Point2f>& points, int view);

}  // namespace tristereo
