#include "calib/calibration.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/calibration_file.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/image_limits.h"
#include "core/output_target.h"

namespace tristereo {

namespace {

const char* const kViewNames[3] = {"left", "middle", "right"};

cv::Mat to_grey(const cv::Mat& image) {
  cv::Mat g = image;
  if (g.channels() == 3) cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
  if (g.channels() == 4) cv::cvtColor(g, g, cv::COLOR_BGRA2GRAY);
  if (g.depth() == CV_16U) g.convertTo(g, CV_8U, 1.0 / 257.0);
  if (g.depth() == CV_32F) g.convertTo(g, CV_8U, 255.0);
  if (g.type() != CV_8UC1) throw Error("calibration: unsupported image type");
  return g;
}

bool find_board(const cv::Mat& grey, cv::Size board, std::vector<cv::Point2f>& corners) {
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  if (!cv::findChessboardCorners(grey, board, corners, flags)) return false;
  cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-5));
  return true;
}

double degrees_between(const cv::Vec3d& a, const cv::Vec3d& b) {
  const double c = a.dot(b) / (cv::norm(a) * cv::norm(b));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / CV_PI;
}

cv::Vec3d centre(const cv::Mat& R, const cv::Mat& T) {
  const cv::Mat c = -R.t() * T;
  return {c.at<double>(0), c.at<double>(1), c.at<double>(2)};
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

void CalibrationOptions::validate() const {
  if (board.width < 2 || board.height < 2) {
    throw Error("calibration: the board needs at least 2 x 2 inner corners");
  }
  if (board.width % 2 == board.height % 2) {
    throw Error("calibration: a " + std::to_string(board.width) + "x" +
                std::to_string(board.height) +
                " board is symmetric (its corner order is ambiguous); use one odd and one even "
                "count of inner corners, e.g. 9x6");
  }
  if (!(square > 0)) throw Error("calibration: the square size must be positive (metres)");
  if (min_views < 3) throw Error("calibration: at least 3 views are needed");
  if (!(max_collinearity_degrees > 0)) throw Error("calibration: collinearity limit must be > 0");
}

RigGeometry TrinocularCalibration::rig() const {
  RigGeometry g;
  g.layout = layout;
  g.focal_px = P[0].at<double>(0, 0);
  g.cx = P[0].at<double>(0, 2);
  g.cy = P[0].at<double>(1, 2);
  // Rectified P_k = [f 0 cx f*Tx_k; 0 f cy f*Ty_k; 0 0 1 0], Tx_k = -baseline for a camera on
  // the Left's right, Ty_k = +baseline for one above it.
  if (layout == RigLayout::kLShaped) {
    g.baseline_lt = P[1].at<double>(1, 3) / P[1].at<double>(1, 1);
  } else {
    g.baseline_lm = -P[1].at<double>(0, 3) / P[1].at<double>(0, 0);
  }
  g.baseline_lr = -P[2].at<double>(0, 3) / P[2].at<double>(0, 0);
  g.width = image_size.width;
  g.height = image_size.height;
  return g;
}

namespace {

using Corners = std::vector<std::vector<cv::Point2f>>;  // per used triple, the board's corners

const char* view_name(RigLayout layout, int v) {
  return v == 1 && layout == RigLayout::kLShaped ? "top" : kViewNames[v];
}

// The corners of the board in every triple where all three views find it; the others are
// named in `r.rejected`.
void find_boards(const std::vector<cv::Mat>* const (&views)[3], const CalibrationOptions& o,
                 cv::Size size, Corners (&points)[3], CalibrationReport& r) {
  for (size_t i = 0; i < views[0]->size(); ++i) {
    std::vector<cv::Point2f> found[3];
    std::string missing;
    for (int v = 0; v < 3; ++v) {
      const cv::Mat& image = (*views[v])[i];
      if (image.size() != size) {
        throw Error("calibration: " + std::string(view_name(o.layout, v)) + " image " +
                    std::to_string(i) + " is " + std::to_string(image.cols) + "x" +
                    std::to_string(image.rows) + ", the first left one " +
                    std::to_string(size.width) + "x" + std::to_string(size.height));
      }
      if (!find_board(to_grey(image), o.board, found[v])) {
        missing += std::string(missing.empty() ? "" : ", ") + view_name(o.layout, v);
      }
    }
    if (!missing.empty()) {
      r.rejected.emplace_back(static_cast<int>(i), "board not found in " + missing);
      continue;
    }
    r.used.push_back(static_cast<int>(i));
    for (int v = 0; v < 3; ++v) points[v].push_back(found[v]);
  }
}

// Each camera's intrinsics, then both pairs' poses with the intrinsics fixed.
void calibrate_cameras(const Corners (&points)[3], const CalibrationOptions& o,
                       TrinocularCalibration& c) {
  std::vector<cv::Point3f> board;
  for (int y = 0; y < o.board.height; ++y) {
    for (int x = 0; x < o.board.width; ++x) {
      board.emplace_back(static_cast<float>(x * o.square), static_cast<float>(y * o.square), 0.f);
    }
  }
  const std::vector<std::vector<cv::Point3f>> objects(points[0].size(), board);
  const cv::TermCriteria precise(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-7);
  for (int v = 0; v < 3; ++v) {
    std::vector<cv::Mat> rvecs, tvecs;
    c.camera_rms[v] = cv::calibrateCamera(objects, points[v], c.image_size, c.K[v], c.D[v], rvecs,
                                          tvecs, 0, precise);
  }
  cv::Mat E, F;
  c.stereo_rms[0] =
      cv::stereoCalibrate(objects, points[0], points[1], c.K[0], c.D[0], c.K[1], c.D[1],
                          c.image_size, c.R12, c.T12, E, F, cv::CALIB_FIX_INTRINSIC, precise);
  c.stereo_rms[1] =
      cv::stereoCalibrate(objects, points[0], points[2], c.K[0], c.D[0], c.K[2], c.D[2],
                          c.image_size, c.R13, c.T13, E, F, cv::CALIB_FIX_INTRINSIC, precise);
}

// The wide pair defines the rig's line and the rectified frame (stereoRectify, no invalid
// pixels in L and R); Middle is rotated into the same frame and shares its intrinsics, so that
// d_LR = r * d_LM holds exactly for a collinear rig. (cv::rectify3Collinear instead fits the
// third camera its own focal length and principal point, which breaks that relation by about
// half a pixel on our rendered rig.)
void rectify_in_line(const CalibrationOptions& o, TrinocularCalibration& c, CalibrationReport& r) {
  const cv::Vec3d to_middle = centre(c.R12, c.T12), to_right = centre(c.R13, c.T13);
  r.angle_degrees = degrees_between(to_middle, to_right);
  if (r.angle_degrees > o.max_collinearity_degrees) {
    throw Error(
        cv::format("calibration: the rig is not collinear: Left->Middle and Left->Right "
                   "differ by %.2f degrees (at most %.2f)",
                   r.angle_degrees, o.max_collinearity_degrees));
  }
  if (cv::norm(to_right) <= cv::norm(to_middle)) {
    throw Error(
        cv::format("calibration: Right (%.4f m from Left) must be farther from Left than "
                   "Middle (%.4f m): swap the image sets?",
                   cv::norm(to_right), cv::norm(to_middle)));
  }
  cv::stereoRectify(c.K[0], c.D[0], c.K[2], c.D[2], c.image_size, c.R13, c.T13, c.R[0], c.R[2],
                    c.P[0], c.P[2], c.Q, cv::CALIB_ZERO_DISPARITY, 0.0, c.image_size);
  c.R[1] = c.R[0] * c.R12.t();
  const cv::Mat middle_rectified = c.R[0] * cv::Mat(to_middle);
  c.P[1] = c.P[0].clone();
  c.P[1].at<double>(0, 3) = -c.P[0].at<double>(0, 0) * middle_rectified.at<double>(0);
  // Off the line: the part of Middle's position that rectification cannot remove.
  r.middle_off_line_m = std::hypot(middle_rectified.at<double>(1), middle_rectified.at<double>(2));
}

// Where the centre of `view`'s image lands under rotation R[view] and intrinsics f, (0, 0).
cv::Point2d rectified_centre(const TrinocularCalibration& c, int view, double f) {
  const std::vector<cv::Point2f> centre{{0.5f * static_cast<float>(c.image_size.width - 1),
                                         0.5f * static_cast<float>(c.image_size.height - 1)}};
  const cv::Mat P = (cv::Mat_<double>(3, 3) << f, 0, 0, 0, f, 0, 0, 0, 1);
  std::vector<cv::Point2f> out;
  cv::undistortPoints(centre, out, c.K[view], c.D[view], c.R[view], P);
  return out[0];
}

// One rotation for the three: x along Left->Right, y (down) against the part of Left->Top
// orthogonal to x, so that Left and Right share rows and Left and Top columns; one intrinsic
// matrix for the three (the mean focal length; the principal point where the image centres land
// on average: zero disparity at infinity in both directions).
void rectify_l_shaped(const CalibrationOptions& o, TrinocularCalibration& c, CalibrationReport& r) {
  const cv::Vec3d to_top = centre(c.R12, c.T12), to_right = centre(c.R13, c.T13);
  r.angle_degrees = degrees_between(to_top, to_right);
  if (std::abs(r.angle_degrees - 90) > o.max_collinearity_degrees) {
    throw Error(cv::format(
        "calibration: the rig is not L-shaped: Left->Top and Left->Right are %.2f degrees "
        "apart (a right angle within %.2f)",
        r.angle_degrees, o.max_collinearity_degrees));
  }
  const cv::Vec3d ex = cv::normalize(to_right);
  const cv::Vec3d ey = cv::normalize(-(to_top - to_top.dot(ex) * ex));
  const cv::Vec3d ez = ex.cross(ey);
  if (ez[2] <= 0) {
    throw Error(
        "calibration: Top must lie above Left (its images upright): it is below it, or the "
        "Top and Right image sets are swapped");
  }
  const cv::Mat rotation =
      (cv::Mat_<double>(3, 3) << ex[0], ex[1], ex[2], ey[0], ey[1], ey[2], ez[0], ez[1], ez[2]);
  c.R[0] = rotation;
  c.R[1] = rotation * c.R12.t();
  c.R[2] = rotation * c.R13.t();
  double f = 0;
  for (int v = 0; v < 3; ++v) f += (c.K[v].at<double>(0, 0) + c.K[v].at<double>(1, 1)) / 6;
  cv::Point2d mean_centre;
  for (int v = 0; v < 3; ++v) mean_centre += rectified_centre(c, v, f) / 3;
  const double cx = 0.5 * (c.image_size.width - 1) - mean_centre.x,
               cy = 0.5 * (c.image_size.height - 1) - mean_centre.y;
  const cv::Mat P0 = (cv::Mat_<double>(3, 4) << f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0);
  const double b_lr = ex.dot(to_right), b_lt = -ey.dot(to_top);
  for (int v = 0; v < 3; ++v) c.P[v] = P0.clone();
  c.P[1].at<double>(1, 3) = f * b_lt;
  c.P[2].at<double>(0, 3) = -f * b_lr;
  c.Q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, f, 0, 0, 1 / b_lr, 0);
  r.middle_off_line_m = std::hypot(ex.dot(to_top), ez.dot(to_top));
}

// The disparity across view v's epipolar lines of every used corner: y_L - y_v (x_L - x_v for
// an L-shaped rig's Top).
std::vector<double> cross_disparities(const TrinocularCalibration& c, const Corners (&points)[3],
                                      int v) {
  const bool columns = v == 1 && c.layout == RigLayout::kLShaped;
  std::vector<double> out;
  for (size_t i = 0; i < points[0].size(); ++i) {
    const auto l = rectify_points(c, points[0][i], 0), o = rectify_points(c, points[v][i], v);
    for (size_t k = 0; k < l.size(); ++k)
      out.push_back(columns ? l[k].x - o[k].x : l[k].y - o[k].y);
  }
  return out;
}

// What the estimated poses leave across the epipolar lines is mostly a constant (a pitch error,
// an offset from the line at the boards' depth): each of the other two views takes the principal
// row (Top: column) that puts its corners on Left's rows (columns), which leaves the disparities
// along the baselines, and so their ratio, unchanged.
void align_principal_points(TrinocularCalibration& c, const Corners (&points)[3]) {
  for (int v = 1; v < 3; ++v) {
    const bool columns = v == 1 && c.layout == RigLayout::kLShaped;
    c.P[v].at<double>(columns ? 0 : 1, 2) += percentile(cross_disparities(c, points, v), 0.5);
  }
}

void measure_alignment(const TrinocularCalibration& c, const Corners (&points)[3],
                       CalibrationReport& r) {
  std::vector<double> rows, columns;
  for (int v = 1; v < 3; ++v) {
    std::vector<double>& into = v == 1 && c.layout == RigLayout::kLShaped ? columns : rows;
    for (const double d : cross_disparities(c, points, v)) into.push_back(std::abs(d));
  }
  r.vertical_median = percentile(rows, 0.5);
  r.vertical_p95 = percentile(rows, 0.95);
  r.column_median = percentile(columns, 0.5);
  r.column_p95 = percentile(columns, 0.95);
}

}  // namespace

TrinocularCalibration calibrate_trinocular(const std::vector<cv::Mat>& left,
                                           const std::vector<cv::Mat>& middle,
                                           const std::vector<cv::Mat>& right,
                                           const CalibrationOptions& o, CalibrationReport* report) {
  o.validate();
  const char* second = view_name(o.layout, 1);
  if (left.size() != middle.size() || left.size() != right.size()) {
    throw Error("calibration: " + std::to_string(left.size()) + " left, " +
                std::to_string(middle.size()) + " " + second + " and " +
                std::to_string(right.size()) +
                " right images; they are matched by order, so the counts must agree");
  }
  if (left.empty()) throw Error("calibration: no images");
  CalibrationReport r;
  TrinocularCalibration c;
  c.layout = o.layout;
  c.image_size = left.front().size();
  Corners points[3];
  const std::vector<cv::Mat>* const views[3] = {&left, &middle, &right};
  find_boards(views, o, c.image_size, points, r);
  c.views = static_cast<int>(r.used.size());
  if (c.views < o.min_views) {
    throw Error("calibration: the board was found by all three cameras in " +
                std::to_string(c.views) + " of " + std::to_string(left.size()) +
                " image triples; at least " + std::to_string(o.min_views) + " are needed");
  }
  calibrate_cameras(points, o, c);
  if (o.layout == RigLayout::kLShaped) {
    rectify_l_shaped(o, c, r);
  } else {
    rectify_in_line(o, c, r);
  }
  c.ratio = c.rig().ratio();
  align_principal_points(c, points);
  const RigGeometry g = c.rig();
  const bool l_shaped = o.layout == RigLayout::kLShaped;
  const double b_second = l_shaped ? g.baseline_lt : g.baseline_lm;
  if (!(b_second > 0 && g.baseline_lr > 0)) {
    throw Error(
        cv::format("calibration: after rectification %s must lie %s Left and Right on its right "
                   "(baselines %.4f and %.4f m): a rig mounted the other way round",
                   l_shaped ? "Top" : "Middle", l_shaped ? "above" : "on the right of", b_second,
                   g.baseline_lr));
  }
  measure_alignment(c, points, r);
  if (report) *report = r;
  return c;
}

std::vector<cv::Point2f> rectify_points(const TrinocularCalibration& c,
                                        const std::vector<cv::Point2f>& points, int view) {
  std::vector<cv::Point2f> out;
  cv::undistortPoints(points, out, c.K[view], c.D[view], c.R[view], c.P[view]);
  return out;
}

void write_calibration(const std::string& path, const TrinocularCalibration& c) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  cv::FileStorage fs(json ? ".json" : ".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "image_width" << c.image_size.width << "image_height" << c.image_size.height;
  fs << "layout" << rig_layout_name(c.layout);
  for (int v = 0; v < 3; ++v) {
    fs << "K" + std::to_string(v + 1) << c.K[v] << "D" + std::to_string(v + 1) << c.D[v];
  }
  fs << "R12" << c.R12 << "T12" << c.T12 << "R13" << c.R13 << "T13" << c.T13;
  for (int v = 0; v < 3; ++v) fs << "R" + std::to_string(v + 1) << c.R[v];
  for (int v = 0; v < 3; ++v) fs << "P" + std::to_string(v + 1) << c.P[v];
  fs << "Q" << c.Q << "ratio" << c.ratio << "views" << c.views;
  for (int v = 0; v < 3; ++v) fs << "rms_camera" + std::to_string(v + 1) << c.camera_rms[v];
  fs << "rms_stereo_12" << c.stereo_rms[0] << "rms_stereo_13" << c.stereo_rms[1];
  write_file_atomically(path, fs.releaseAndGetString());
}

namespace {

// A camera matrix [fx 0 cx; 0 fy cy; 0 0 1] (skew allowed) of a camera that sees `size`.
void check_camera_matrix(const cv::Mat& K, cv::Size size, const std::string& name,
                         const std::string& origin) {
  const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1), cx = K.at<double>(0, 2),
               cy = K.at<double>(1, 2);
  for (const double f : {fx, fy}) {
    if (!(f > 0 && f <= 1e6)) {
      throw Error(
          fmt::format("{}: '{}' has a focal length of {:g} px; expected a positive one up "
                      "to 1e6",
                      origin, name, f));
    }
  }
  if (!(cx >= 0 && cx < size.width && cy >= 0 && cy < size.height)) {
    throw Error(
        fmt::format("{}: '{}' puts the principal point at ({:g}, {:g}), outside the "
                    "{}x{} images",
                    origin, name, cx, cy, size.width, size.height));
  }
  if (K.at<double>(1, 0) != 0 || K.at<double>(2, 0) != 0 || K.at<double>(2, 1) != 0 ||
      K.at<double>(2, 2) != 1) {
    throw Error(origin + ": '" + name + "' is not a camera matrix (its last row must be 0 0 1)");
  }
}

// A rotation: orthonormal with determinant 1 (to the precision a YAML file keeps).
void check_rotation(const cv::Mat& R, const std::string& name, const std::string& origin) {
  const double off = cv::norm(R * R.t() - cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF);
  const double det = cv::determinant(R);
  if (!(off < 1e-4) || !(std::abs(det - 1) < 1e-4)) {
    throw Error(
        fmt::format("{}: '{}' is not a rotation (R R^T differs from I by {:.3g}, "
                    "det {:.6g}; expected orthonormal with det 1)",
                    origin, name, off, det));
  }
}

}  // namespace

void validate_calibration(const TrinocularCalibration& c, const std::string& origin) {
  check_image_side(c.image_size.width, c.image_size.height,
                   origin + ": image_width x image_height");
  for (int v = 0; v < 3; ++v) {
    const std::string k = std::to_string(v + 1);
    check_camera_matrix(c.K[v], c.image_size, "K" + k, origin);
    check_rotation(c.R[v], "R" + k, origin);
    double lo = 0, hi = 0;
    cv::minMaxLoc(c.D[v], &lo, &hi);
    if (!(std::max(-lo, hi) <= 1e6)) {
      throw Error(
          fmt::format("{}: 'D{}' holds a distortion coefficient of {:g}; expected "
                      "magnitudes up to 1e6",
                      origin, k, std::abs(lo) > std::abs(hi) ? lo : hi));
    }
  }
  check_rotation(c.R12, "R12", origin);
  check_rotation(c.R13, "R13", origin);
  for (const auto& [T, name] : {std::pair{&c.T12, "T12"}, std::pair{&c.T13, "T13"}}) {
    const double b = cv::norm(*T);
    if (!(b >= 1e-4 && b <= 1e3)) {
      throw Error(
          fmt::format("{}: '{}' puts the camera {:g} m from Left; expected a baseline "
                      "between 0.1 mm and 1 km",
                      origin, name, b));
    }
  }
  const RigGeometry rig = c.rig();
  rig.validate(origin);
  if (!(std::abs(c.ratio - rig.ratio()) <= 1e-3 * rig.ratio())) {
    throw Error(
        fmt::format("{}: 'ratio' is {:g}, but P2 and P3 give {:g}", origin, c.ratio, rig.ratio()));
  }
}

namespace {

// A calibration's entries as numbers and matrices of the sizes it needs; errors name the entry
// and where the file gives it.
class EntryReader {
 public:
  EntryReader(CalibrationEntries entries, const std::string& path)
      : entries_(std::move(entries)), path_(path) {}

  cv::Mat matrix(const std::string& name, int rows, int cols) const {
    const FileMatrix& m = file_matrix(name);
    if (m.rows != rows || m.cols != cols) {
      throw Error(fmt::format("{}: '{}' is {}x{}, expected {}x{}", origin(name), name, m.rows,
                              m.cols, rows, cols));
    }
    return finite(m, name);
  }
  // Distortion: a row or a column of OpenCV's 4 to 14 coefficients, as one row.
  cv::Mat distortion(const std::string& name) const {
    const FileMatrix& m = file_matrix(name);
    const int n = m.rows * m.cols;
    if ((m.rows != 1 && m.cols != 1) || n < 4 || n > 14) {
      throw Error(
          fmt::format("{}: '{}' is {}x{}; expected a row of 4 to 14 distortion "
                      "coefficients",
                      origin(name), name, m.rows, m.cols));
    }
    return finite(m, name).reshape(1, 1);
  }
  double number(const std::string& name) const {
    const auto it = entries_.numbers.find(name);
    if (it == entries_.numbers.end()) throw Error(missing(name, true));
    if (!std::isfinite(it->second)) {
      throw Error(origin(name) + ": '" + name + "' is not a finite number");
    }
    return it->second;
  }
  // A text entry, `fallback` where the file has none (older files lack newer entries).
  std::string text(const std::string& name, const std::string& fallback) const {
    if (!entries_.origins.count(name)) return fallback;
    const auto it = entries_.texts.find(name);
    if (it == entries_.texts.end()) {
      throw Error(origin(name) + ": '" + name + "' is not a plain text (e.g. " + fallback + ")");
    }
    return it->second;
  }
  // Where `name` is given, for the errors of a value read from it.
  std::string where(const std::string& name) const {
    return entries_.origins.count(name) ? origin(name) : path_;
  }
  int whole_number(const std::string& name) const {
    const double v = number(name);
    if (!(v == std::floor(v) && std::abs(v) <= std::numeric_limits<int>::max())) {
      throw Error(fmt::format("{}: '{}' is {:g}; expected a whole number", origin(name), name, v));
    }
    return static_cast<int>(v);
  }

 private:
  std::string origin(const std::string& name) const { return entries_.origins.at(name); }
  // Why `name` is not the number (or matrix) asked for: absent, or another kind of entry.
  std::string missing(const std::string& name, bool number) const {
    if (!entries_.origins.count(name)) {
      return path_ + ": " + (number ? "no number" : "no") + " '" + name + "'";
    }
    const auto other = entries_.others.find(name);
    const auto text = entries_.texts.find(name);
    const std::string is = entries_.numbers.count(name)    ? "a number"
                           : entries_.matrices.count(name) ? "an opencv-matrix"
                           : text != entries_.texts.end()  ? "the text '" + text->second + "'"
                                                           : other->second;
    return origin(name) + ": '" + name + "' is " + is + "; expected " +
           (number ? "a number" : "an opencv-matrix");
  }
  const FileMatrix& file_matrix(const std::string& name) const {
    const auto it = entries_.matrices.find(name);
    if (it == entries_.matrices.end()) throw Error(missing(name, false));
    return it->second;
  }
  cv::Mat finite(const FileMatrix& m, const std::string& name) const {
    cv::Mat out = cv::Mat(m.rows, m.cols, CV_64F, const_cast<double*>(m.data.data())).clone();
    if (!cv::checkRange(out)) {
      throw Error(origin(name) + ": '" + name + "' holds NaN or infinite values");
    }
    return out;
  }

  CalibrationEntries entries_;
  std::string path_;
};

}  // namespace

TrinocularCalibration read_calibration(const std::string& path) {
  require_regular_file(path, "calibration file");
  const std::vector<uint8_t> bytes = read_file_bytes(path);
  return parse_calibration(std::string(bytes.begin(), bytes.end()), path);
}

TrinocularCalibration parse_calibration(const std::string& text, const std::string& path) {
  const EntryReader file(parse_calibration_entries(text, path), path);
  TrinocularCalibration c;
  c.image_size = {file.whole_number("image_width"), file.whole_number("image_height")};
  try {
    c.layout = parse_rig_layout(file.text("layout", "inline"));
  } catch (const Error& e) {
    throw Error(file.where("layout") + ": 'layout': " + e.what());
  }
  for (int v = 0; v < 3; ++v) {
    const std::string k = std::to_string(v + 1);
    c.K[v] = file.matrix("K" + k, 3, 3);
    c.D[v] = file.distortion("D" + k);
    c.R[v] = file.matrix("R" + k, 3, 3);
    c.P[v] = file.matrix("P" + k, 3, 4);
  }
  c.R12 = file.matrix("R12", 3, 3);
  c.T12 = file.matrix("T12", 3, 1);
  c.R13 = file.matrix("R13", 3, 3);
  c.T13 = file.matrix("T13", 3, 1);
  c.Q = file.matrix("Q", 4, 4);
  c.ratio = file.number("ratio");
  c.views = file.whole_number("views");
  for (int v = 0; v < 3; ++v) c.camera_rms[v] = file.number("rms_camera" + std::to_string(v + 1));
  c.stereo_rms[0] = file.number("rms_stereo_12");
  c.stereo_rms[1] = file.number("rms_stereo_13");
  validate_calibration(c, path);
  return c;
}

Rectifier::Rectifier(const TrinocularCalibration& c) : size_(c.image_size), layout_(c.layout) {
  check_image_side(size_.width, size_.height, "rectify: the calibration's image size");
  for (int v = 0; v < 3; ++v) {
    cv::initUndistortRectifyMap(c.K[v], c.D[v], c.R[v], c.P[v], size_, CV_32FC1, map_x_[v],
                                map_y_[v]);
  }
}

Rectifier::Rectifier(cv::Size size, const ViewRectification (&views)[3], const std::string& origin)
    : size_(size) {
  check_image_side(size.width, size.height, origin + ": the image size");
  for (int v = 0; v < 3; ++v) {
    const ViewRectification& m = views[v];
    const std::string name = std::string(kViewNames[v]) + " ";
    auto shaped = [&](const cv::Mat& a, int rows, int cols, const char* entry) {
      if (a.rows != rows || a.cols != cols || a.type() != CV_64FC1 || !cv::checkRange(a)) {
        throw Error(fmt::format("{}: the {}{} is not a finite {}x{} matrix", origin, name, entry,
                                rows, cols));
      }
    };
    shaped(m.K, 3, 3, "K");
    shaped(m.R, 3, 3, "R");
    shaped(m.P, 3, 4, "P");
    check_camera_matrix(m.K, size, name + "K", origin);
    check_rotation(m.R, name + "R", origin);
    if (!(m.P.at<double>(0, 0) > 0 && m.P.at<double>(0, 0) <= 1e6)) {
      throw Error(
          fmt::format("{}: the {}P has a focal length of {:g} px; expected a positive "
                      "one up to 1e6",
                      origin, name, m.P.at<double>(0, 0)));
    }
    const int n = static_cast<int>(m.D.total());
    if (n != 0 && (n < 4 || n > 14 || m.D.type() != CV_64FC1 ||
                   !cv::checkRange(m.D, true, nullptr, -1e6, 1e6))) {
      throw Error(
          fmt::format("{}: the {}D ({} coefficients) is not 4 to 14 finite distortion "
                      "coefficients of magnitudes up to 1e6",
                      origin, name, n));
    }
    cv::initUndistortRectifyMap(m.K, m.D, m.R, m.P, size_, CV_32FC1, map_x_[v], map_y_[v]);
  }
}

cv::Mat Rectifier::rectify(const cv::Mat& image, int view) const {
  if (image.size() != size_) {
    throw Error("rectify: a " + std::string(view_name(layout_, view)) + " image of " +
                std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                ", the calibration's size is " + std::to_string(size_.width) + "x" +
                std::to_string(size_.height));
  }
  cv::Mat out;
  cv::remap(image, out, map_x_[view], map_y_[view], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

}  // namespace tristereo
