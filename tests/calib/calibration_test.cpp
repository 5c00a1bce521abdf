#include "calib/calibration.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <functional>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/calib_test_util.h"
#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

struct RenderedViews {
  std::vector<PinholeCamera> cameras;
  std::vector<cv::Mat> images[3];
};

RenderedViews render_views(const std::vector<PinholeCamera>& cameras, const ChessboardSpec& board,
                           int count, uint64_t seed) {
  RenderedViews r;
  r.cameras = cameras;
  const auto poses = testing::board_poses(cameras, board, count, seed);
  for (int v = 0; v < 3; ++v) {
    const ChessboardRenderer renderer(cameras[v], 2);
    for (const BoardPose& p : poses) r.images[v].push_back(renderer.render(board, p));
  }
  return r;
}

CalibrationOptions options_for(const ChessboardSpec& board) {
  CalibrationOptions o;
  o.board = cv::Size(board.cols, board.rows);
  o.square = board.square;
  return o;
}

const ChessboardSpec kBoard{9, 6, 0.05};  // a board that fills much of the view

// The board's corners found again in the rectified views of triple i: -1, or the first view
// where the board is not found.
int find_rectified_corners(const Rectifier& rectifier, const RenderedViews& views, int i,
                           std::vector<cv::Point2f> (&corners)[3]) {
  for (int k = 0; k < 3; ++k) {
    const cv::Mat rectified = rectifier.rectify(views.images[k][i], k);
    if (!cv::findChessboardCorners(rectified, cv::Size(9, 6), corners[k])) return k;
    cv::cornerSubPix(rectified, corners[k], cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-5));
  }
  return -1;
}

// The rendered rig's 14 views and their calibration, computed once for the tests that read it.
struct Calibrated {
  RenderedViews views;
  TrinocularCalibration calibration;
  CalibrationReport report;
};
const Calibrated& calibrated() {
  static const Calibrated c = [] {
    Calibrated r;
    r.views = render_views(testing::rendered_rig(), kBoard, 14, 5);
    r.calibration = calibrate_trinocular(r.views.images[0], r.views.images[1], r.views.images[2],
                                         options_for(kBoard), &r.report);
    return r;
  }();
  return c;
}

TEST(Calibration, RecoversTheRigOfRenderedChessboards) {
  const RenderedViews& v = calibrated().views;
  const CalibrationReport& report = calibrated().report;
  const TrinocularCalibration& c = calibrated().calibration;
  EXPECT_EQ(c.views, 14);
  EXPECT_TRUE(report.rejected.empty());
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(c.camera_rms[k], 0.2) << k;
    EXPECT_NEAR(c.K[k].at<double>(0, 0), v.cameras[k].K(0, 0), 0.01 * v.cameras[k].K(0, 0)) << k;
  }
  const RigGeometry g = c.rig();
  const double lm = cv::norm(v.cameras[1].centre()), lr = cv::norm(v.cameras[2].centre());
  EXPECT_NEAR(g.baseline_lm, lm, 0.01 * lm);
  EXPECT_NEAR(g.baseline_lr, lr, 0.01 * lr);
  EXPECT_NEAR(g.ratio(), lr / lm, 0.005 * lr / lm);
  EXPECT_DOUBLE_EQ(c.ratio, g.ratio());
  EXPECT_LT(report.vertical_p95, 0.3);
  EXPECT_LT(report.middle_off_line_m, 0.002);
  // The rectified cameras share focal length and principal column (so d_LR = r * d_LM) and
  // differ by a shift along x; the principal rows differ by what aligns the rows.
  for (int k = 1; k < 3; ++k) {
    EXPECT_EQ(c.P[k].at<double>(0, 0), c.P[0].at<double>(0, 0)) << k;
    EXPECT_EQ(c.P[k].at<double>(1, 1), c.P[0].at<double>(1, 1)) << k;
    EXPECT_EQ(c.P[k].at<double>(0, 2), c.P[0].at<double>(0, 2)) << k;
    EXPECT_NEAR(c.P[k].at<double>(1, 2), c.P[0].at<double>(1, 2), 2.0) << k;
    EXPECT_EQ(c.P[k].at<double>(1, 3), 0) << k;
    EXPECT_EQ(c.P[k].at<double>(2, 3), 0) << k;
  }
}

TEST(Calibration, RectifiedImagesOfANewBoardShareRows) {
  const TrinocularCalibration& c = calibrated().calibration;
  const Rectifier rectifier(c);
  const RenderedViews fresh = render_views(testing::rendered_rig(), kBoard, 2, 77);
  std::vector<double> dy;
  double bias = 0;
  int corners_seen = 0;
  for (int i = 0; i < 2; ++i) {
    std::vector<cv::Point2f> corners[3];
    ASSERT_EQ(find_rectified_corners(rectifier, fresh, i, corners), -1) << "triple " << i;
    for (size_t p = 0; p < corners[0].size(); ++p) {
      dy.push_back(std::abs(corners[0][p].y - corners[1][p].y));
      dy.push_back(std::abs(corners[0][p].y - corners[2][p].y));
      // Disparities follow the baselines: d_LR = r * d_LM, up to the corners' own noise.
      const double d_lm = corners[0][p].x - corners[1][p].x,
                   d_lr = corners[0][p].x - corners[2][p].x;
      bias += d_lr - c.rig().ratio() * d_lm;
      ++corners_seen;
    }
  }
  // Corners found again in resampled images carry ~0.2 px of their own noise per view: the
  // rows and the ratio are checked on their median and mean (the calibration's own corners,
  // rectified exactly, are held to 0.3 px at the 95th percentile above).
  EXPECT_LT(std::abs(bias / corners_seen), 0.1) << bias / corners_seen;
  std::sort(dy.begin(), dy.end());
  EXPECT_LT(dy[dy.size() / 2], 0.15);
  EXPECT_LT(dy[dy.size() * 95 / 100], 0.5);
}

TEST(Calibration, RefusesWhatIsNotATrinocularCollinearRig) {
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const RenderedViews v = render_views(testing::rendered_rig(), kBoard, 6, 9);
  const CalibrationOptions o = options_for(kBoard);
  // Unmatched counts.
  std::vector<cv::Mat> fewer(v.images[2].begin(), v.images[2].end() - 1);
  EXPECT_NE(message([&] {
              calibrate_trinocular(v.images[0], v.images[1], fewer, o);
            }).find("matched by order"),
            std::string::npos);
  // A board missing from one camera: that triple is rejected and named; too few remain.
  std::vector<cv::Mat> blank = v.images[1];
  for (int i = 0; i < 2; ++i) blank[i] = cv::Mat(blank[i].size(), CV_8U, cv::Scalar(128));
  CalibrationReport report;
  EXPECT_NE(message([&] {
              calibrate_trinocular(v.images[0], blank, v.images[2], o, &report);
            }).find("in 4 of 6"),
            std::string::npos);
  CalibrationOptions few = o;
  few.min_views = 4;
  calibrate_trinocular(v.images[0], blank, v.images[2], few, &report);
  ASSERT_EQ(report.rejected.size(), 2u);
  EXPECT_EQ(report.rejected[0].first, 0);
  EXPECT_NE(report.rejected[0].second.find("middle"), std::string::npos);
  // Right 3 cm above the line through Left and Middle: not collinear.
  const RenderedViews bent = render_views(testing::rendered_rig(0.20, 0.03), kBoard, 6, 9);
  EXPECT_NE(message([&] {
              calibrate_trinocular(bent.images[0], bent.images[1], bent.images[2], o);
            }).find("not collinear"),
            std::string::npos);
  // Middle and Right swapped.
  EXPECT_NE(message([&] {
              calibrate_trinocular(v.images[0], v.images[2], v.images[1], o);
            }).find("farther"),
            std::string::npos);
  CalibrationOptions symmetric = o;
  symmetric.board = cv::Size(8, 6);
  EXPECT_NE(message([&] { symmetric.validate(); }).find("ambiguous"), std::string::npos);
}

// The rendered L-shaped rig's 14 views (Top above Left, Right to its right) and their calibration.
const Calibrated& calibrated_l_shaped() {
  static const Calibrated c = [] {
    Calibrated r;
    r.views = render_views(testing::l_shaped_rig(), kBoard, 14, 5);
    CalibrationOptions o = options_for(kBoard);
    o.layout = RigLayout::kLShaped;
    r.calibration =
        calibrate_trinocular(r.views.images[0], r.views.images[1], r.views.images[2], o, &r.report);
    return r;
  }();
  return c;
}

TEST(Calibration, RecoversAnLShapedRigAndAlignsRowsAndColumns) {
  const RenderedViews& v = calibrated_l_shaped().views;
  const CalibrationReport& report = calibrated_l_shaped().report;
  const TrinocularCalibration& c = calibrated_l_shaped().calibration;
  EXPECT_EQ(c.layout, RigLayout::kLShaped);
  EXPECT_EQ(c.views, 14);
  const RigGeometry g = c.rig();
  EXPECT_EQ(g.layout, RigLayout::kLShaped);
  // The rectified baselines are the centres' distances along the rectified axes.
  const double lt = -v.cameras[1].centre()[1], lr = v.cameras[2].centre()[0];
  EXPECT_NEAR(g.baseline_lt, lt, 0.005 * lt);
  EXPECT_NEAR(g.baseline_lr, lr, 0.005 * lr);
  EXPECT_NEAR(c.ratio, lr / lt, 0.005 * lr / lt);
  EXPECT_NEAR(report.angle_degrees, 90, 0.5);
  EXPECT_LT(report.middle_off_line_m, 0.002);
  // The corners it found, rectified: rows of Left and Right, columns of Left and Top agree to
  // their detection noise (camera RMS ~0.1 px).
  EXPECT_LT(report.vertical_p95, 0.3) << report.vertical_p95;
  EXPECT_LT(report.column_p95, 0.3) << report.column_p95;
  // The rectification itself, on the exact corners of boards it has not seen (no detection
  // noise): rows and columns to 0.2 px at the 95th percentile.
  std::vector<double> rows, columns;
  for (const BoardPose& pose : testing::board_poses(v.cameras, kBoard, 6, 31)) {
    std::vector<cv::Point2f> at[3];
    for (int k = 0; k < 3; ++k) {
      at[k] = rectify_points(c, project_corners(v.cameras[k], kBoard, pose), k);
    }
    for (size_t p = 0; p < at[0].size(); ++p) {
      rows.push_back(std::abs(at[0][p].y - at[2][p].y));
      columns.push_back(std::abs(at[0][p].x - at[1][p].x));
    }
  }
  for (std::vector<double>* d : {&rows, &columns}) {
    std::sort(d->begin(), d->end());
    EXPECT_LT((*d)[d->size() * 95 / 100], 0.2) << (d == &rows ? "rows" : "columns");
  }
  // One focal length; Top differs from Left by a shift along y alone, Right along x alone.
  for (int k = 1; k < 3; ++k) {
    EXPECT_EQ(c.P[k].at<double>(0, 0), c.P[0].at<double>(0, 0)) << k;
    EXPECT_EQ(c.P[k].at<double>(1, 1), c.P[0].at<double>(1, 1)) << k;
  }
  EXPECT_EQ(c.P[1].at<double>(0, 3), 0);
  EXPECT_GT(c.P[1].at<double>(1, 3), 0);
  EXPECT_EQ(c.P[1].at<double>(1, 2), c.P[0].at<double>(1, 2));  // Top keeps Left's rows' origin
  EXPECT_EQ(c.P[2].at<double>(0, 2), c.P[0].at<double>(0, 2));  // Right keeps its columns'
  EXPECT_EQ(c.P[2].at<double>(1, 3), 0);
}

TEST(Calibration, RectifiedImagesOfAnLShapedRigShareRowsAndColumns) {
  const TrinocularCalibration& c = calibrated_l_shaped().calibration;
  const Rectifier rectifier(c);
  const RenderedViews fresh = render_views(testing::l_shaped_rig(), kBoard, 2, 77);
  std::vector<double> dy, dx;
  double bias = 0;
  int corners_seen = 0;
  for (int i = 0; i < 2; ++i) {
    std::vector<cv::Point2f> corners[3];
    ASSERT_EQ(find_rectified_corners(rectifier, fresh, i, corners), -1) << "triple " << i;
    for (size_t p = 0; p < corners[0].size(); ++p) {
      dy.push_back(std::abs(corners[0][p].y - corners[2][p].y));
      dx.push_back(std::abs(corners[0][p].x - corners[1][p].x));
      // Top sees the point d / r further down: d_LR = r * d_LT.
      const double d_lt = corners[1][p].y - corners[0][p].y,
                   d_lr = corners[0][p].x - corners[2][p].x;
      bias += d_lr - c.rig().ratio() * d_lt;
      ++corners_seen;
    }
  }
  // As for the in-line rig: resampled corners carry ~0.2 px of their own noise per view.
  EXPECT_LT(std::abs(bias / corners_seen), 0.1) << bias / corners_seen;
  for (std::vector<double>* d : {&dy, &dx}) {
    std::sort(d->begin(), d->end());
    EXPECT_LT((*d)[d->size() / 2], 0.15);
    EXPECT_LT((*d)[d->size() * 95 / 100], 0.5);
  }
}

TEST(Calibration, RefusesWhatIsNotAnLShapedRig) {
  CalibrationOptions o = options_for(kBoard);
  o.layout = RigLayout::kLShaped;
  // The in-line rig's Middle as Top: on the L-R line, not at a right angle.
  const RenderedViews in_line = render_views(testing::rendered_rig(), kBoard, 6, 9);
  EXPECT_NE(testing::thrown_message([&] {
              calibrate_trinocular(in_line.images[0], in_line.images[1], in_line.images[2], o);
            }).find("not L-shaped"),
            std::string::npos);
  // Top 10 cm below Left.
  const RenderedViews below = render_views(testing::l_shaped_rig(0.10), kBoard, 6, 9);
  EXPECT_NE(testing::thrown_message([&] {
              calibrate_trinocular(below.images[0], below.images[1], below.images[2], o);
            }).find("above Left"),
            std::string::npos);
  // Top 3 cm off the vertical through Left: 16.7 degrees from a right angle.
  const RenderedViews slanted = render_views(testing::l_shaped_rig(-0.10, 0.03), kBoard, 6, 9);
  EXPECT_NE(testing::thrown_message([&] {
              calibrate_trinocular(slanted.images[0], slanted.images[1], slanted.images[2], o);
            }).find("not L-shaped"),
            std::string::npos);
}

TEST(Calibration, AnLShapedCalibrationRoundTripsWithItsLayout) {
  const TrinocularCalibration& c = calibrated_l_shaped().calibration;
  const std::string path = ::testing::TempDir() + "/calib_l_shaped.yaml";
  for (const std::string& file : {path, path + ".json"}) {
    write_calibration(file, c);
    const TrinocularCalibration back = read_calibration(file);
    EXPECT_EQ(back.layout, RigLayout::kLShaped) << file;
    for (int k = 0; k < 3; ++k) EXPECT_LT(cv::norm(back.P[k], c.P[k], cv::NORM_INF), 1e-12);
    EXPECT_DOUBLE_EQ(back.rig().baseline_lt, c.rig().baseline_lt);
  }
  // A file without the entry is in line (files written before it); a layout of another name is
  // refused naming the file and the entry.
  const auto without_layout = [](const std::string& text, const std::string& instead) {
    const size_t at = text.find("layout: ");
    return text.substr(0, at) + instead + text.substr(text.find('\n', at) + 1);
  };
  const std::string old = ::testing::TempDir() + "/calib_in_line.yaml";
  write_calibration(old, calibrated().calibration);
  ASSERT_NE(testing::read_text(old).find("layout: inline"), std::string::npos);
  EXPECT_EQ(parse_calibration(without_layout(testing::read_text(old), ""), "old.yaml").layout,
            RigLayout::kInline);
  const std::string odd = without_layout(testing::read_text(path), "layout: cross\n");
  const std::string message = testing::thrown_message([&] { parse_calibration(odd, "odd.yaml"); });
  EXPECT_NE(message.find("odd.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("'layout'"), std::string::npos) << message;
}

TEST(Calibration, FilesRoundTripAndBadFilesNameWhatIsWrong) {
  const TrinocularCalibration& c = calibrated().calibration;
  const std::string path = ::testing::TempDir() + "/calib_roundtrip.yaml";
  write_calibration(path, c);
  const TrinocularCalibration back = read_calibration(path);
  EXPECT_EQ(back.image_size, c.image_size);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(cv::norm(back.K[k], c.K[k], cv::NORM_INF), 1e-12);
    EXPECT_LT(cv::norm(back.P[k], c.P[k], cv::NORM_INF), 1e-12);
    EXPECT_LT(cv::norm(back.D[k], c.D[k], cv::NORM_INF), 1e-12);
  }
  EXPECT_DOUBLE_EQ(back.ratio, c.ratio);
  EXPECT_EQ(back.views, c.views);
  // The same as FileStorage's JSON.
  write_calibration(path + ".json", c);
  const TrinocularCalibration json = read_calibration(path + ".json");
  EXPECT_NE(testing::read_text(path + ".json").find("\"type_id\": \"opencv-matrix\""),
            std::string::npos);
  for (int k = 0; k < 3; ++k) EXPECT_LT(cv::norm(json.P[k], c.P[k], cv::NORM_INF), 1e-12);
  EXPECT_DOUBLE_EQ(json.ratio, c.ratio);
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  fs << "image_width" << 480 << "image_height" << 360;
  fs.release();
  try {
    read_calibration(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'K1'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  // A NaN in a matrix (the rectified Left view came out black, with a "valid" disparity) or in
  // the distortion, or an infinite ratio: errors naming the entry.
  auto spoiled = [&](const std::string& entry, auto spoil) {
    TrinocularCalibration bad = c;  // cv::Mat copies share their data: the shared rig's stay
    for (int k = 0; k < 3; ++k) {
      bad.K[k] = c.K[k].clone();
      bad.D[k] = c.D[k].clone();
    }
    spoil(bad);
    write_calibration(path, bad);
    try {
      read_calibration(path);
    } catch (const Error& e) {
      return std::string(e.what()).find("'" + entry + "'") != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(spoiled("K1", [](TrinocularCalibration& b) { b.K[0].at<double>(0, 0) = NAN; }));
  EXPECT_TRUE(spoiled("D2", [](TrinocularCalibration& b) { b.D[1].at<double>(0, 1) = NAN; }));
  EXPECT_TRUE(spoiled("ratio", [](TrinocularCalibration& b) { b.ratio = INFINITY; }));
}

// A rectifier from each view's K, D, R, P (a ROS camera_info's) is the calibration's, and a view
// whose model makes no sense is refused naming it.
TEST(Calibration, ARectifierFromViewModelsIsTheCalibrationsAndChecksThem) {
  const TrinocularCalibration& c = calibrated().calibration;
  auto views = [&] {
    std::array<ViewRectification, 3> v;
    for (int k = 0; k < 3; ++k) {
      v[k] = {c.K[k].clone(), c.D[k].clone(), c.R[k].clone(), c.P[k].clone()};
    }
    return v;
  };
  auto make = [&](const std::array<ViewRectification, 3>& v) {
    const ViewRectification array[3] = {v[0], v[1], v[2]};
    return Rectifier(c.image_size, array, "infos");
  };
  const Rectifier from_views = make(views()), from_calibration(c);
  for (int k = 0; k < 3; ++k) {
    const cv::Mat image = calibrated().views.images[k][0];
    EXPECT_EQ(
        cv::norm(from_views.rectify(image, k), from_calibration.rectify(image, k), cv::NORM_INF),
        0);
  }
  auto refusal = [&](auto spoil) -> std::string {
    std::array<ViewRectification, 3> v = views();
    spoil(v);
    try {
      make(v);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(refusal([](std::array<ViewRectification, 3>& v) { v[0].D = cv::Mat(); }),
            "no error");  // no distortion
  const std::pair<std::string, std::function<void(std::array<ViewRectification, 3>&)>> cases[] = {
      {"infos: the left K is not a finite 3x3 matrix",
       [](std::array<ViewRectification, 3>& v) { v[0].K.at<double>(0, 0) = NAN; }},
      {"infos: 'middle R' is not a rotation",
       [](std::array<ViewRectification, 3>& v) { v[1].R = 0.0; }},
      {"infos: the right D (3 coefficients) is not 4 to 14",
       [](std::array<ViewRectification, 3>& v) { v[2].D = cv::Mat::zeros(1, 3, CV_64F); }},
      {"infos: the right P has a focal length of 0",
       [](std::array<ViewRectification, 3>& v) { v[2].P = 0.0; }},
      {"infos: 'left K' puts the principal point at",
       [](std::array<ViewRectification, 3>& v) { v[0].K.at<double>(0, 2) = -1; }},
  };
  for (const auto& [words, spoil] : cases) {
    const std::string what = refusal(spoil);
    EXPECT_NE(what.find(words), std::string::npos) << words << " / " << what;
  }
}

// Values that are numbers but make no sense are refused with the entry named: a rectified view
// of such a calibration is black, and its depths and points nonsense.
TEST(Calibration, ACalibrationOfNonsenseIsRefusedNamingTheEntry) {
  const TrinocularCalibration& c = calibrated().calibration;
  const std::string path = ::testing::TempDir() + "/calib_nonsense.yaml";
  auto refusal = [&](auto spoil) -> std::string {
    TrinocularCalibration bad = c;
    for (int k = 0; k < 3; ++k) {
      bad.K[k] = c.K[k].clone();
      bad.R[k] = c.R[k].clone();
      bad.P[k] = c.P[k].clone();
    }
    bad.R12 = c.R12.clone();
    bad.T13 = c.T13.clone();
    spoil(bad);
    write_calibration(path, bad);
    try {
      read_calibration(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(refusal([](TrinocularCalibration&) {}), "no error");
  const std::pair<std::string, std::function<void(TrinocularCalibration&)>> cases[] = {
      {"'K1' has a focal length of 1e+300",
       [](TrinocularCalibration& b) { b.K[0].at<double>(0, 0) = 1e300; }},
      {"'K2' has a focal length of 0",
       [](TrinocularCalibration& b) { b.K[1].at<double>(1, 1) = 0; }},
      {"'K3' puts the principal point at",
       [](TrinocularCalibration& b) { b.K[2].at<double>(0, 2) = -5; }},
      {"'R1' is not a rotation", [](TrinocularCalibration& b) { b.R[0] = 0.0; }},
      {"'R12' is not a rotation", [](TrinocularCalibration& b) { b.R12 = -b.R12; }},  // det -1
      {"'T13' puts the camera 0 m from Left", [](TrinocularCalibration& b) { b.T13 = 0.0; }},
      {"rig field 'focal_px' must be a positive number up to 1e+06 px",
       [](TrinocularCalibration& b) { b.P[0].at<double>(0, 0) = 0; }},
      {"image_width x image_height: 40000x",
       [](TrinocularCalibration& b) { b.image_size.width = 40000; }},
      {"'ratio' is 3", [](TrinocularCalibration& b) { b.ratio = 3; }},
  };
  for (const auto& [words, spoil] : cases) {
    const std::string what = refusal(spoil);
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(words), std::string::npos) << words << " / " << what;
  }
  // A matrix header promising more than its data (OpenCV would allocate it first: 86 GB).
  write_calibration(path, c);
  {
    std::string text = testing::read_text(path);
    const size_t k1 = text.find("K1:");
    const size_t rows = text.find("rows: 3", k1);
    text.replace(rows, 7, "rows: 100000000");
    std::ofstream(path) << text;
  }
  try {
    read_calibration(path);
    FAIL() << "expected the huge K1 to be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'K1' is 100000000x3 with 9 values"), std::string::npos)
        << e.what();
  }
  // An entry given twice: OpenCV would keep the last one.
  write_calibration(path, c);
  { std::ofstream(path, std::ios::app) << "ratio: 2.\n"; }
  try {
    read_calibration(path);
    FAIL() << "expected the second 'ratio' to be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'ratio' is given twice"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tristereo
