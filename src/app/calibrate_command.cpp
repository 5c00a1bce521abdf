// `tristereo calibrate` and `tristereo rectify`: a rig of three cameras from chessboard images,
// and raw views taken to its rectified frame.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "app/commands.h"
#include "calib/calibration.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "data/image_io.h"
#include "data/list_file.h"

namespace fs = std::filesystem;

namespace tristereo::app {

namespace {

// "9x6" -> (9, 6): columns x rows of inner corners.
cv::Size parse_board(const std::string& text) {
  int cols = 0, rows = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &cols, &x, &rows, &extra) != 3 || x != 'x') {
    throw Error("--board '" + text + "': expected COLSxROWS inner corners, e.g. 9x6");
  }
  return {cols, rows};
}

struct CalibrateOptions {
  std::string left, middle, top, right, out = "calib.yaml";
  std::string board = "9x6";
  CalibrationOptions calibration;
};

void print_report(const TrinocularCalibration& c, const CalibrationReport& r,
                  const std::vector<std::string>& left) {
  std::cout << fmt::format("{} of {} image triples used", r.used.size(), left.size());
  for (const auto& [i, why] : r.rejected) {
    std::cout << fmt::format("\n  rejected {}: {}", left[static_cast<size_t>(i)], why);
  }
  const RigGeometry g = c.rig();
  const bool l_shaped = c.layout == RigLayout::kLShaped;
  const char* second = l_shaped ? "top" : "middle";
  const char* pair = l_shaped ? "L-T" : "L-M";
  std::cout << fmt::format(
      "\nreprojection RMS (px): left {:.3f}, {} {:.3f}, right {:.3f}; stereo {} {:.3f}, "
      "L-R {:.3f}\n"
      "baselines (rectified): {} {:.4f} m, L-R {:.4f} m, ratio r = {:.4f}\n"
      "rectified focal length {:.2f} px, principal point ({:.2f}, {:.2f})\n",
      c.camera_rms[0], second, c.camera_rms[1], c.camera_rms[2], pair, c.stereo_rms[0],
      c.stereo_rms[1], pair, l_shaped ? g.baseline_lt : g.baseline_lm, g.baseline_lr, g.ratio(),
      g.focal_px, g.cx, g.cy);
  if (l_shaped) {
    std::cout << fmt::format(
        "L shape: Left->Top and Left->Right {:.2f} degrees apart, Top {:.2f} mm off the "
        "vertical through Left\n"
        "rectified corners across the epipolar lines: L-R rows median {:.3f} px, 95th "
        "percentile {:.3f} px; L-T columns median {:.3f} px, 95th percentile {:.3f} px\n",
        r.angle_degrees, 1000 * r.middle_off_line_m, r.vertical_median, r.vertical_p95,
        r.column_median, r.column_p95);
    return;
  }
  std::cout << fmt::format(
      "collinearity: Left->Middle and Left->Right {:.2f} degrees apart, Middle {:.2f} mm off "
      "the L-R line\n"
      "rectified vertical disparity of the corners: median {:.3f} px, 95th percentile {:.3f} "
      "px\n",
      r.angle_degrees, 1000 * r.middle_off_line_m, r.vertical_median, r.vertical_p95);
}

void run_calibrate(const CalibrateOptions& o) {
  CalibrationOptions co = o.calibration;
  co.board = parse_board(o.board);
  if (o.middle.empty() == o.top.empty()) {
    throw Error(
        "calibrate: give --middle (a rig in line) or --top (an L-shaped rig, Top above Left), "
        "one of them");
  }
  co.layout = o.top.empty() ? RigLayout::kInline : RigLayout::kLShaped;
  co.validate();
  if (fs::path(o.out).filename() == "rig.json") {  // before the work: it would be overwritten
    throw Error("--out " + o.out +
                ": the rig is written beside the calibration as rig.json; name the "
                "calibration otherwise (calib.yaml, calib.json)");
  }
  const std::vector<std::string> files[3] = {
      glob_files(o.left), glob_files(o.top.empty() ? o.middle : o.top), glob_files(o.right)};
  std::vector<cv::Mat> images[3];
  {
    ProgressBar bar("read",
                    static_cast<int64_t>(files[0].size() + files[1].size() + files[2].size()),
                    "images");
    for (int v = 0; v < 3; ++v) {
      for (const std::string& f : files[v]) {
        images[v].push_back(read_image_as_stored(f));
        bar.advance(1, f);
      }
    }
  }
  CalibrationReport report;
  const TrinocularCalibration c =
      calibrate_trinocular(images[0], images[1], images[2], co, &report);
  print_report(c, report, files[0]);
  if (fs::path(o.out).has_parent_path()) fs::create_directories(fs::path(o.out).parent_path());
  write_calibration(o.out, c);
  const std::string rig = (fs::path(o.out).parent_path() / "rig.json").string();
  write_rig(rig, c.rig());
  std::cout << fmt::format("wrote {} and {}\n", o.out, rig);
}

struct RectifyOptions {
  std::string calib, left, middle, top, right, list, root, out;
};

// `second`: Middle's image, or an L-shaped rig's Top's.
void write_rectified(const Rectifier& rectifier, const std::string& left, const std::string& second,
                     const std::string& right, const fs::path& dir) {
  fs::create_directories(dir);
  const std::string inputs[3] = {left, second, right};
  const bool l_shaped = rectifier.layout() == RigLayout::kLShaped;
  const char* names[3] = {"left.png", l_shaped ? "top.png" : "middle.png", "right.png"};
  for (int v = 0; v < 3; ++v) {
    if (inputs[v].empty()) continue;
    const cv::Mat out = rectifier.rectify(read_image_as_stored(inputs[v]), v);
    const std::string path = (dir / names[v]).string();
    write_image_as_stored(path, out);
  }
}

void run_rectify(const RectifyOptions& o) {
  const Rectifier rectifier(read_calibration(o.calib));
  const bool l_shaped = rectifier.layout() == RigLayout::kLShaped;
  if (l_shaped ? !o.middle.empty() : !o.top.empty()) {
    throw Error("rectify: " + o.calib +
                (l_shaped ? " is an L-shaped rig's: give --top, not --middle"
                          : " is an in-line rig's: give --middle, not --top"));
  }
  if (!o.list.empty()) {
    const auto entries =
        read_list_file(o.list, 3, 3, l_shaped ? "left top right" : "left middle right");
    ProgressBar bar("rectify", static_cast<int64_t>(entries.size()), "triples");
    for (const ListEntry& e : entries) {
      auto at = [&](size_t k) { return (fs::path(o.root) / e.fields[k]).string(); };
      write_rectified(rectifier, at(0), at(1), at(2),
                      fs::path(o.out) / fs::path(e.fields[0]).stem());
      bar.advance(1, e.fields[0]);
    }
    return;
  }
  if (o.left.empty() || o.right.empty()) {
    throw Error("rectify: give --left, --right (and --middle or --top), or --list and --root");
  }
  write_rectified(rectifier, o.left, l_shaped ? o.top : o.middle, o.right, o.out);
  spdlog::info("wrote the rectified views to {}", o.out);
}

}  // namespace

void add_calibrate_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "calibrate a trinocular rig from chessboard images taken by the three cameras at the "
      "same moments (matched by sorted order), and rectify it: in line (--middle) Left, Middle "
      "and Right on rows; L-shaped (--top) Left and Right on rows, Left and Top on columns. "
      "Writes calib.yaml (OpenCV FileStorage) and the rectified rig.json beside it");
  cmd->add_option("--left", o->left, "Left images, a shell pattern in quotes ('calib/left_*.png')")
      ->required();
  cmd->add_option("--middle", o->middle, "Middle images, a pattern (a rig in line)");
  cmd->add_option("--top", o->top, "Top images, a pattern (an L-shaped rig: Top above Left)");
  cmd->add_option("--right", o->right, "Right images, a pattern")->required();
  cmd->add_option("--board", o->board,
                  "inner corners COLSxROWS (one odd and one even count, e.g. 9x6)")
      ->capture_default_str();
  cmd->add_option("--square", o->calibration.square, "square size, metres")
      ->required()
      ->check(above(0));
  cmd->add_option("--min-views", o->calibration.min_views,
                  "image triples in which all three cameras must find the board")
      ->capture_default_str();
  cmd->add_option("--max-angle", o->calibration.max_collinearity_degrees,
                  "largest departure from the layout, degrees: the angle between Left->Middle "
                  "and Left->Right; L-shaped, that of Left->Top and Left->Right from a right "
                  "angle")
      ->capture_default_str();
  cmd->add_option("--out", o->out,
                  "calibration file, OpenCV FileStorage YAML (JSON if it ends in .json); rig.json "
                  "is written "
                  "beside it")
      ->capture_default_str();
  cmd->callback([o, &run] { run = [o] { run_calibrate(*o); }; });
}

void add_rectify_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<RectifyOptions>();
  CLI::App* cmd =
      app.add_subcommand("rectify",
                         "take raw views to a calibration's rectified frame (left.png, middle.png "
                         "or top.png, right.png), one triple or a list");
  cmd->add_option("--calib", o->calib, "calibration from tristereo calibrate")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--left", o->left, "Left image");
  cmd->add_option("--middle", o->middle, "Middle image (a calibration in line)");
  cmd->add_option("--top", o->top, "Top image (an L-shaped calibration)");
  cmd->add_option("--right", o->right, "Right image");
  cmd->add_option("--list", o->list,
                  "list file, one triple a line: left middle right (L-shaped: left top right; "
                  "relative to --root); each goes to OUT/<left stem>/");
  cmd->add_option("--root", o->root, "root of the list's paths");
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->callback([o, &run] { run = [o] { run_rectify(*o); }; });
}

}  // namespace tristereo::app
