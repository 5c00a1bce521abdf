// The `tristereo` binary as a user runs it.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "calib/calib_test_util.h"
#include "calib/calibration.h"
#include "core/rig.h"
#include "data/pfm.h"
#include "io/state_dict.h"
#include "test_util.h"

namespace tristereo {
namespace {

struct Result {
  int status;
  std::string output;
};

Result run_cli(const std::string& args, const testing::TempDir& dir) {
  const std::string out = dir.file("cli_output.txt");
  const int status =
      std::system((std::string(TRISTEREO_BINARY) + " " + args + " >" + out + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing::read_text(out)};
}

TEST(Cli, ProfilePrintsJsonFigures) {
  testing::TempDir dir;
  const Result r = run_cli("--threads 2 profile --height 64 --width 128 --maxdisp 64 --json", dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["params"].get<int64_t>(), 4210304);
  EXPECT_GT(j["macs_thop"].get<int64_t>(), j["macs"].get<int64_t>());
  EXPECT_TRUE(j["per_module"].contains("ga.narrow"));
  EXPECT_EQ(j["variant"], "pre_hg_ga");
}

TEST(Cli, ExportWritesAStateDictThatLoadsBack) {
  testing::TempDir dir;
  const Result r = run_cli("export --seed 3 --maxdisp 32 --out " + dir.file("w.pt"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const WeightsFile w = read_weights(dir.file("w.pt"));
  EXPECT_FALSE(w.config.has_value());
  ModelConfig c;
  c.maxdisp = 32;
  TriStereoNet net(c);
  EXPECT_TRUE(load_state_dict(*net, w.state).complete());
  // Exporting what was exported changes nothing.
  const Result again =
      run_cli("export --weights " + dir.file("w.pt") + " --out " + dir.file("w2.pt"), dir);
  ASSERT_EQ(again.status, 0) << again.output;
  const WeightsFile w2 = read_weights(dir.file("w2.pt"));
  ASSERT_EQ(w2.state.size(), w.state.size());
  for (size_t i = 0; i < w.state.size(); ++i) {
    EXPECT_TRUE(torch::equal(w.state[i].second, w2.state[i].second));
  }
}

TEST(Cli, CheckpointCarriesItsVariant) {
  testing::TempDir dir;
  ASSERT_EQ(
      run_cli("export --format checkpoint --variant hg_top --maxdisp 32 --out " + dir.file("c.pt"),
              dir)
          .status,
      0);
  const Result r =
      run_cli("profile --weights " + dir.file("c.pt") + " --height 32 --width 64 --json", dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["variant"], "hg_top");
  EXPECT_EQ(j["maxdisp"].get<int>(), 32);
}

// The cameras of a rendered rig of `layout` and the name of its second view.
std::vector<PinholeCamera> rendered_cameras(RigLayout layout) {
  return layout == RigLayout::kLShaped ? testing::l_shaped_rig() : testing::rendered_rig();
}
const char* second_view(RigLayout layout) {
  return layout == RigLayout::kLShaped ? "top" : "middle";
}

// Renders `count` chessboard triples of the rendered rig of `layout` into dir/calib/{left,
// middle (top),right}_NN.png and returns the --left/--middle (--top)/--right patterns that name
// them.
std::string render_calibration_views(const testing::TempDir& dir, int count,
                                     RigLayout layout = RigLayout::kInline) {
  const ChessboardSpec board{9, 6, 0.05};
  const auto cameras = rendered_cameras(layout);
  const auto poses = testing::board_poses(cameras, board, count, 5);
  const char* names[3] = {"left", second_view(layout), "right"};
  std::filesystem::create_directories(dir.file("calib"));
  std::string patterns;
  for (int v = 0; v < 3; ++v) {
    const ChessboardRenderer renderer(cameras[v], 2);
    for (size_t i = 0; i < poses.size(); ++i) {
      cv::imwrite(dir.file(fmt::format("calib/{}_{:02d}.png", names[v], i)),
                  renderer.render(board, poses[i]));
    }
    patterns +=
        fmt::format(" --{} '{}'", names[v], dir.file(fmt::format("calib/{}_*.png", names[v])));
  }
  return patterns;
}

TEST(Cli, CalibrateRectifyAndInferOnRawViewsOfARenderedRig) {
  testing::TempDir dir;
  const std::string sets = render_calibration_views(dir, 9);
  // A calibration named rig.json would be overwritten by the rig: refused before any work.
  Result r = run_cli("calibrate" + sets + " --square 0.05 --out " + dir.file("out/rig.json"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("name the calibration otherwise"), std::string::npos) << r.output;
  r = run_cli("calibrate" + sets + " --board 9x6 --square 0.05 --out " + dir.file("out/calib.yaml"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("9 of 9 image triples used"), std::string::npos) << r.output;
  const size_t ratio_at = r.output.find("ratio r = ");
  ASSERT_NE(ratio_at, std::string::npos) << r.output;
  EXPECT_NEAR(std::stod(r.output.substr(ratio_at + 10)), 2.0, 0.01) << r.output;
  const RigGeometry rig = read_rig(dir.file("out/rig.json"));
  EXPECT_NEAR(rig.ratio(), 2.0, 0.01);
  EXPECT_NEAR(read_calibration(dir.file("out/calib.yaml")).rig().baseline_lr, rig.baseline_lr,
              1e-9);
  // Rectified views, and the network on raw ones, rectified on the fly.
  const std::string raw = " --left " + dir.file("calib/left_00.png") + " --middle " +
                          dir.file("calib/middle_00.png") + " --right " +
                          dir.file("calib/right_00.png");
  r = run_cli("rectify --calib " + dir.file("out/calib.yaml") + raw + " --out " + dir.file("rect"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"left.png", "middle.png", "right.png"}) {
    EXPECT_EQ(cv::imread(dir.file(std::string("rect/") + f)).size(), cv::Size(480, 360)) << f;
  }
  ASSERT_EQ(run_cli("export --format checkpoint --fp16 --maxdisp 32 --out " + dir.file("w.pt"), dir)
                .status,
            0);
  r = run_cli("infer --method net --weights " + dir.file("w.pt") + " --calib " +
                  dir.file("out/calib.yaml") + raw + " --out " + dir.file("o"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("o/depth.pfm"))) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("o/points.ply"))) << r.output;
  // Unmatched image counts, and a rig file beside a calibration, are refused with the reason.
  std::filesystem::remove(dir.file("calib/right_08.png"));
  r = run_cli("calibrate" + sets + " --square 0.05 --out " + dir.file("bad.yaml"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("matched by order"), std::string::npos) << r.output;
  r = run_cli("infer --calib " + dir.file("out/calib.yaml") + " --rig " + dir.file("out/rig.json") +
                  raw + " --out " + dir.file("o2"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("not both"), std::string::npos) << r.output;
  r = run_cli("calibrate" + sets + " --board 8x6 --square 0.05", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("ambiguous"), std::string::npos) << r.output;
}

TEST(Cli, CalibrateAndRectifyAnLShapedRig) {
  testing::TempDir dir;
  const std::string sets = render_calibration_views(dir, 9, RigLayout::kLShaped);
  Result r =
      run_cli("calibrate" + sets + " --square 0.05 --out " + dir.file("out/calib.yaml"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("baselines (rectified): L-T 0.1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("L-T columns median"), std::string::npos) << r.output;
  const RigGeometry rig = read_rig(dir.file("out/rig.json"));
  EXPECT_EQ(rig.layout, RigLayout::kLShaped);
  EXPECT_NEAR(rig.ratio(), 2.0, 0.01);
  const std::string raw = " --left " + dir.file("calib/left_00.png") + " --top " +
                          dir.file("calib/top_00.png") + " --right " +
                          dir.file("calib/right_00.png");
  r = run_cli("rectify --calib " + dir.file("out/calib.yaml") + raw + " --out " + dir.file("rect"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(cv::imread(dir.file("rect/top.png")).size(), cv::Size(480, 360));
  // The second view named for the other layout, or both named: refused, saying which to give.
  r = run_cli("rectify --calib " + dir.file("out/calib.yaml") + " --left " +
                  dir.file("calib/left_00.png") + " --middle " + dir.file("calib/top_00.png") +
                  " --right " + dir.file("calib/right_00.png") + " --out " + dir.file("rect2"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("give --top, not --middle"), std::string::npos) << r.output;
  r = run_cli("calibrate" + sets + " --middle '" + dir.file("calib/top_*.png") +
                  "' --square 0.05 --out " + dir.file("both.yaml"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("one of them"), std::string::npos) << r.output;
  r = run_cli("infer --method tri-sgm --calib " + dir.file("out/calib.yaml") + " --left " +
                  dir.file("calib/left_00.png") + " --middle " + dir.file("calib/top_00.png") +
                  " --right " + dir.file("calib/right_00.png") + " --out " + dir.file("o"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("is L-shaped, but left_00 has no Top view"), std::string::npos)
      << r.output;
}

// Smooth random texture (bilinear value noise on 6 mm and 24 mm grids): nothing repeats, so
// that matching errors come from the geometry under test, not from ambiguity.
PlaneTexture noise_texture(uint64_t seed) {
  auto grid = std::make_shared<cv::Mat>(512, 512, CV_32F);
  cv::RNG(seed).fill(*grid, cv::RNG::UNIFORM, 0.0, 1.0);
  return [grid](double x, double y) {
    auto sample = [&](double spacing, int offset) {
      const double gx = x / spacing + 256, gy = y / spacing + 256;
      const int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
      const double fx = gx - ix, fy = gy - iy;
      auto at = [&](int i, int j) {
        return grid->at<float>((j + offset) & 511, (i + offset) & 511);
      };
      return (1 - fy) * ((1 - fx) * at(ix, iy) + fx * at(ix + 1, iy)) +
             fy * ((1 - fx) * at(ix, iy + 1) + fx * at(ix + 1, iy + 1));
    };
    return 0.1 + 0.6 * sample(0.006, 0) + 0.3 * sample(0.024, 100);
  };
}

// Mean relative depth error, and the share of pixels with a depth, over the window where every
// view sees the plane (the left columns have no match in Right).
std::pair<double, double> relative_depth_error(const cv::Mat& depth, const cv::Mat& truth,
                                               const cv::Rect& window) {
  double sum = 0;
  int with_depth = 0;
  for (int y = window.y; y < window.br().y; ++y) {
    for (int x = window.x; x < window.br().x; ++x) {
      const float d = depth.at<float>(y, x), t = truth.at<float>(y, x);
      if (!(d > 0) || !(t > 0)) continue;
      sum += std::abs(d - t) / t;
      ++with_depth;
    }
  }
  return {sum / std::max(with_depth, 1), static_cast<double>(with_depth) / window.area()};
}

// Raw views (distorted, rotated, off the line) of a textured slanted plane, run through infer
// --calib, give depth about as good as the same plane rendered by the ideal rectified rig and run
// with its rig.json: the calibration and the on-the-fly rectification cost little accuracy.
void expect_raw_views_give_the_depth_of_rectified_ones(RigLayout layout) {
  testing::TempDir dir;
  const bool l_shaped = layout == RigLayout::kLShaped;
  const Result calibrated =
      run_cli("calibrate" + render_calibration_views(dir, 9, layout) +
                  " --board 9x6 --square 0.05 --out " + dir.file("calib.yaml"),
              dir);
  ASSERT_EQ(calibrated.status, 0) << calibrated.output;
  const TrinocularCalibration c = read_calibration(dir.file("calib.yaml"));
  const auto cameras = rendered_cameras(layout);
  BoardPose plane;  // 1.2 m ahead, turned 0.25 rad about y and 0.1 rad about x
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.1, 0.25, 0.0), R);
  plane.R = cv::Matx33d(R);
  plane.t = {0.1, 0.0, 1.2};
  const PlaneTexture texture = noise_texture(21);
  // The ideal rectified rig: the calibration's rectified Left camera, Middle and Right on its
  // x axis at their true distances (an L-shaped rig's Top on its y axis, above).
  const double f = c.P[0].at<double>(0, 0), cx = c.P[0].at<double>(0, 2),
               cy = c.P[0].at<double>(1, 2);
  const cv::Matx33d R1(c.R[0]);
  const char* names[3] = {"left", second_view(layout), "right"};
  std::string raw, rectified;
  for (int v = 0; v < 3; ++v) {
    PinholeCamera ideal;
    ideal.size = cameras[v].size;
    ideal.K = cv::Matx33d(f, 0, cx, 0, f, cy, 0, 0, 1);
    ideal.R = R1;
    const double b = cv::norm(cameras[v].centre());
    ideal.t = v == 1 && l_shaped ? cv::Vec3d(0, b, 0) : -cv::Vec3d(b, 0, 0);
    cv::imwrite(dir.file(fmt::format("raw_{}.png", names[v])),
                ChessboardRenderer(cameras[v], 2).render_plane(plane, texture));
    cv::imwrite(dir.file(fmt::format("rect_{}.png", names[v])),
                ChessboardRenderer(ideal, 2).render_plane(plane, texture));
    raw += fmt::format(" --{} {}", names[v], dir.file(fmt::format("raw_{}.png", names[v])));
    rectified += fmt::format(" --{} {}", names[v], dir.file(fmt::format("rect_{}.png", names[v])));
  }
  RigGeometry ideal_rig = c.rig();
  ideal_rig.focal_px = f;
  ideal_rig.cx = cx;
  ideal_rig.cy = cy;
  (l_shaped ? ideal_rig.baseline_lt : ideal_rig.baseline_lm) = cv::norm(cameras[1].centre());
  ideal_rig.baseline_lr = cv::norm(cameras[2].centre());
  write_rig(dir.file("ideal_rig.json"), ideal_rig);
  const std::string method = " --method tri-sgm --maxdisp 128 --no-ply";
  Result r = run_cli("--threads 2 infer --calib " + dir.file("calib.yaml") + raw + method +
                         " --out " + dir.file("from_raw"),
                     dir);
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_cli("--threads 2 infer --rig " + dir.file("ideal_rig.json") + rectified + method +
                  " --out " + dir.file("from_rectified"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  // The plane's depth along the rectified Left camera's axis at every rectified pixel.
  const cv::Vec3d n = plane.R * cv::Vec3d(0, 0, 1);
  const double offset = n.dot(plane.t);
  cv::Mat truth(cameras[0].size, CV_32F);
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      const cv::Vec3d ray = R1.t() * cv::Vec3d((x - cx) / f, (y - cy) / f, 1.0);
      truth.at<float>(y, x) = static_cast<float>(offset / n.dot(ray));
    }
  }
  // Right has no match in the left columns (nor Top in the bottom rows: d / r is about 40 px
  // there, where the L-shaped cost caps what one axis alone would say, docs/multi_view.md).
  const cv::Rect window(100, 20, truth.cols - 120, truth.rows - (l_shaped ? 80 : 40));
  const auto [raw_error, raw_share] =
      relative_depth_error(read_pfm(dir.file("from_raw/depth.pfm")), truth, window);
  const auto [rect_error, rect_share] =
      relative_depth_error(read_pfm(dir.file("from_rectified/depth.pfm")), truth, window);
  std::cout << fmt::format(
      "{}: relative depth error: raw views {:.4f} ({:.0f} % with depth), "
      "rectified render {:.4f} ({:.0f} %)\n",
      rig_layout_name(layout), raw_error, 100 * raw_share, rect_error, 100 * rect_share);
  EXPECT_GT(rect_share, 0.8);
  EXPECT_GT(raw_share, 0.8);
  EXPECT_LT(rect_error, 0.02);  // the matcher works on this scene at all
  // Measured 0.0019 against 0.0014 in line, 0.0019 against 0.0013 L-shaped.
  EXPECT_LT(raw_error, 1.5 * rect_error + 0.001);
}

TEST(Cli, RawViewsThroughInferCalibGiveTheDepthOfRectifiedOnes) {
  expect_raw_views_give_the_depth_of_rectified_ones(RigLayout::kInline);
}

TEST(Cli, RawViewsOfAnLShapedRigThroughInferCalibGiveTheDepthOfRectifiedOnes) {
  expect_raw_views_give_the_depth_of_rectified_ones(RigLayout::kLShaped);
}

TEST(Cli, WeightsRunAtTheRangeAndRatioTheCommandLineNames) {
  testing::TempDir dir;
  ASSERT_EQ(
      run_cli("export --format checkpoint --maxdisp 32 --out " + dir.file("c.pt"), dir).status, 0);
  Result r = run_cli(
      "profile --weights " + dir.file("c.pt") + " --maxdisp 64 --height 32 --width 64 --json", dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("trained at maxdisp 32, run at --maxdisp 64"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(r.output.substr(r.output.find('{')))["maxdisp"].get<int>(), 64);
  r = run_cli("profile --weights " + dir.file("c.pt") + " --height 32 --width 64 --json", dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["maxdisp"].get<int>(), 32);  // the weights' own
  r = run_cli("profile --weights " + dir.file("c.pt") + " --variant hg_top --height 32 --width 64",
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("not --variant 'hg_top'"), std::string::npos) << r.output;
  r = run_cli("profile --weights " + dir.file("c.pt") + " --maxdisp 40 --height 32 --width 64",
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("multiple of 16"), std::string::npos) << r.output;
  // A rig's ratio and a different --ratio: which one the user meant is not ours to guess.
  ASSERT_EQ(run_cli("synth --no-preview --out " + dir.file("s") +
                        " --count 1 --height 48 --width 96 --seed 2",
                    dir)
                .status,
            0);
  r = run_cli("infer --method net --weights " + dir.file("c.pt") + " --ratio 3 --rig " +
                  dir.file("s/rig.json") + " --left " + dir.file("s/Left/000000.png") +
                  " --middle " + dir.file("s/Middle/000000.png") + " --right " +
                  dir.file("s/Right/000000.png") + " --out " + dir.file("o"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("contradicts"), std::string::npos) << r.output;
}

TEST(Cli, BadInputIsAClearErrorWithNonZeroExit) {
  testing::TempDir dir;
  Result r = run_cli("profile --height 100 --width 128", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("multiples of 16"), std::string::npos) << r.output;
  r = run_cli("profile --variant nope", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("valid variants"), std::string::npos) << r.output;
  r = run_cli("export --weights /nonexistent.pt --out x.pt", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("/nonexistent.pt"), std::string::npos) << r.output;
  r = run_cli("export --format onnx --out x.onnx", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--height and --width"), std::string::npos) << r.output;
  r = run_cli("export --mode pair --out x.pt", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("only for --format onnx or torchscript"), std::string::npos) << r.output;
  r = run_cli("export --format tflite --out x.pt", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("tflite"), std::string::npos) << r.output;
  // A weights file for another variant: the mismatch names the key and both shapes.
  ASSERT_EQ(
      run_cli("export --variant cost_cat --maxdisp 32 --out " + dir.file("cat.pt"), dir).status, 0);
  r = run_cli("profile --maxdisp 32 --height 32 --width 64 --weights " + dir.file("cat.pt"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("dres0.0.0.weight"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[32, 80, 3, 3, 3]"), std::string::npos) << r.output;
  r = run_cli("--help", dir);
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("profile"), std::string::npos);
  // Refused before the work, naming the cause: more memory than --max-memory allows (with the
  // estimate), a veto model or a cost network that is not there, a cost of no name.
  const std::string tsukuba = testing::source_path("data/samples/middlebury2001/tsukuba/");
  const std::string views = " --left " + tsukuba + "scene1.row3.col3.png --right " + tsukuba +
                            "scene1.row3.col5.png --out " + dir.file("refused");
  const std::vector<std::pair<std::string, std::vector<std::string>>> refused = {
      {"--max-memory 100 --method net --maxdisp 128", {"on 384x288", "needs about"}},
      {"--max-memory 100 --method tri-sgm --maxdisp 128", {"on 384x288", "needs about"}},
      {"--max-memory 100 --method sgbm --maxdisp 128", {"on 384x288", "needs about"}},
      {"--method net --matcher-veto-model /nonexistent_veto.json", {"/nonexistent_veto.json"}},
      {"--method net --matcher-pair-veto-model /nonexistent_veto.json", {"/nonexistent_veto.json"}},
      {"--weights " + testing::source_path("data/weights/tristereo_real.pt"),
       {"--weights", "add --method net"}},
      {"--method tri-sgm --cost learned --cost-model /nonexistent_cost.json",
       {"/nonexistent_cost.json"}},
      {"--method tri-sgm --cost sift", {"--cost", "sift"}}};
  for (const auto& [arguments, says] : refused) {
    r = run_cli("infer " + arguments + views, dir);
    EXPECT_NE(r.status, 0) << arguments;
    for (const std::string& s : says) EXPECT_NE(r.output.find(s), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("refused/disparity.pfm"))) << arguments;
  }
  r = run_cli("infr --left x", dir);  // a misspelt command is named, with the real ones
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("unknown command 'infr': the commands are demo, infer, eval"),
            std::string::npos)
      << r.output;
}

TEST(Cli, NumbersOutsideTheirRangeOrNotFiniteAreErrorsInWords) {
  testing::TempDir dir;
  const std::string tsukuba = testing::source_path("data/samples/middlebury2001/tsukuba/");
  const std::string pair = "infer --left " + tsukuba + "scene1.row3.col3.png --right " + tsukuba +
                           "scene1.row3.col5.png --out " + dir.file("out") + " ";
  // Each is refused before any work, naming the option, the bound in words and the value.
  std::vector<std::pair<std::string, std::string>> cases = {
      {pair + "--min-confidence nan", "--min-confidence: must be a finite number, not nan"},
      {"--threads 1000 " + pair, "--threads: must be between 1 and 256, not 1000"},
      {"--threads 0 " + pair, "--threads: must be between 1 and 256, not 0"},
      {pair + "--ratio 1e9", "--ratio: must be between 1 and 16, not 1e9"},
      {pair + "--color-max -5", "--color-max: must be above 0, not -5"},
      {pair + "--max-depth inf", "--max-depth: must be a finite number, not inf"},
      {pair + "--maxdisp 100000", "--maxdisp: must be between 16 and 1024, not 100000"},
      {pair + "--refine-radius x", "--refine-radius: 'x' is not a whole number"},
      {"eval --dataset middlebury --root " + dir.path().string() + " --samples 0",
       "--samples: must be at least 1, not 0"},
      {"train --config " + testing::source_path("configs/small_cpu.json") + " --max-steps -5",
       "--max-steps: must be at least 1, not -5"},
      // Other views of a Middlebury set: a rig whose ratio they give, which --ratio must match.
      {"eval --dataset middlebury --root " + tsukuba + " --middlebury-views 1,5,3",
       "middlebury views '1,5,3': expected 1,M,R with 1 < M < R <= 6"},
      {"eval --dataset middlebury --root " + tsukuba + " --middlebury-views 1,2,5 --ratio 2",
       "--ratio 2 contradicts --middlebury-views 1,2,5, whose ratio is 4"},
      {"eval --dataset middlebury --root " + testing::source_path("data/samples/middlebury2001") +
           " --middlebury-views 1,2,5",
       "Tsukuba has one triple (col3, col4, col5)"},
      // A range the images cannot hold: every pixel would come out unknown.
      {pair + "--method sgbm --maxdisp 384", "384 px of disparity, but the images are 384 px wide"},
      {pair + "--method tri-sgm --maxdisp 512", "512 px of disparity, but the images are 384"},
      {pair + "--method sgbm --no-pfm --no-png --no-color", "every output is turned off"},
  };
  // Ground truth without a pixel to score: an error naming the sample, not "EPE 0.000".
  ASSERT_EQ(run_cli("synth --no-preview --count 1 --height 64 --width 128 --split 0 --out " +
                        dir.file("s"),
                    dir)
                .status,
            0);
  write_pfm(dir.file("s/Disparity/000000.pfm"), cv::Mat::zeros(64, 128, CV_32F));
  cases.push_back({"eval --method sgbm --maxdisp 32 --dataset carla --root " + dir.file("s") +
                       " --list " + dir.file("s/test.txt"),
                   "000000: no ground-truth pixel with 0 < d < 32"});
  for (const auto& [args, expected] : cases) {
    const Result r = run_cli(args, dir);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(r.output.find("1797"), std::string::npos) << r.output;  // no 309-digit bound
  }
}

}  // namespace
}  // namespace tristereo

namespace tristereo {
namespace {

// `count` synthetic 48 x 96 triples in dir/s (seed `seed`) and fresh fp16 weights of maxdisp 32
// in dir/w.pt: inputs small enough for many runs of the tool.
void synth_and_weights(const testing::TempDir& dir, int count, int seed) {
  ASSERT_EQ(run_cli(fmt::format("synth --no-preview --out {} --count {} --height 48 --width 96 "
                                "--seed {}",
                                dir.file("s"), count, seed),
                    dir)
                .status,
            0);
  ASSERT_EQ(run_cli("export --format checkpoint --fp16 --maxdisp 32 --out " + dir.file("w.pt"), dir)
                .status,
            0);
}

TEST(Cli, InferWritesOutputsForTriplesAndPairsAndRefusesMismatchedViews) {
  testing::TempDir dir;
  synth_and_weights(dir, 1, 2);
  const std::string views = " --left " + dir.file("s/Left/000000.png") + " --middle " +
                            dir.file("s/Middle/000000.png") + " --right " +
                            dir.file("s/Right/000000.png");
  Result r = run_cli("-v infer --method net --weights " + dir.file("w.pt") + views + " --rig " +
                         dir.file("s/rig.json") + " --gt " + dir.file("s/Disparity/000000.pfm") +
                         " --out " + dir.file("o"),
                     dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("EPE"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("network"), std::string::npos) << r.output;  // stage times
  for (const char* f : {"disparity.pfm", "disparity.png", "disparity_color.png", "depth.pfm",
                        "points.ply", "error.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.file(std::string("o/") + f))) << f;
  }
  r = run_cli("infer --method net --weights " + dir.file("w.pt") + " --left " +
                  dir.file("s/Left/000000.png") + " --right " + dir.file("s/Right/000000.png") +
                  " --out " + dir.file("pair"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("binocular"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("pair/points.ply")));  // no rig
  r = run_cli("infer --method net --weights " + dir.file("w.pt") + " --left " +
                  dir.file("s/Left/000000.png") + " --right " +
                  testing::source_path("docs/sample/synthetic_preview.png") + " --out " +
                  dir.file("bad"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("differ in size"), std::string::npos) << r.output;
  r = run_cli("infer --method net --weights " + dir.file("w.pt") + " --list " +
                  dir.file("s/train.txt") + " --root " + dir.file("s") + " --out " +
                  dir.file("many"),
              dir);
  EXPECT_EQ(r.status, 0) << r.output;
}

// The EPE a run with --gt prints.
double printed_epe(const std::string& output) {
  const size_t at = output.find("EPE ");
  return at == std::string::npos ? 1e9 : std::stod(output.substr(at + 4));
}

// A rig of K views: the in-line triple given as two --view images (Right, Middle) is tri-sgm's map
// of the triple exactly; the views against the rig are checked.
TEST(Cli, ARigOfKViewsRunsTriSgmOnEveryView) {
  testing::TempDir dir;
  ASSERT_EQ(run_cli("synth --count 1 --width 192 --height 96 --seed 4 --no-preview --out " +
                        dir.file("s"),
                    dir)
                .status,
            0);
  const RigGeometry rig = read_rig(dir.file("s/rig.json"));
  RigGeometry k_views = rig;
  k_views.views = {RigView{rig.baseline_lr, 0}, RigView{rig.baseline_lm, 0}};
  write_rig(dir.file("views.json"), k_views);
  const std::string left = " --left " + dir.file("s/Left/000000.png"),
                    middle = dir.file("s/Middle/000000.png"),
                    right = dir.file("s/Right/000000.png");
  const Result triple =
      run_cli("infer --method tri-sgm" + left + " --middle " + middle + " --right " + right +
                  " --rig " + dir.file("s/rig.json") + " --out " + dir.file("t"),
              dir);
  ASSERT_EQ(triple.status, 0) << triple.output;
  const Result views =
      run_cli("infer --method tri-sgm" + left + " --view " + right + " --view " + middle +
                  " --rig " + dir.file("views.json") + " --out " + dir.file("v"),
              dir);
  ASSERT_EQ(views.status, 0) << views.output;
  EXPECT_EQ(cv::norm(read_pfm(dir.file("v/disparity.pfm")), read_pfm(dir.file("t/disparity.pfm")),
                     cv::NORM_INF),
            0);
  EXPECT_TRUE(std::filesystem::exists(dir.file("v/points.ply")));
  const auto refused = [&](const std::string& args, const std::string& message) {
    const Result r = run_cli("infer" + args + " --out " + dir.file("x"), dir);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  };
  refused(left + " --view " + right + " --rig " + dir.file("views.json"),
          "1 images of views for a rig of 2 views");
  refused(left + " --middle " + middle + " --right " + right + " --rig " + dir.file("views.json"),
          "names 2 views beside Left: give their images with --view");
  refused(left + " --view " + right + " --view " + middle + " --rig " + dir.file("s/rig.json"),
          "--view needs a --rig whose \"views\"");
  refused(" --method net" + left + " --view " + right + " --view " + middle + " --rig " +
              dir.file("views.json"),
          "a rig of K views runs tri-sgm");
}

// An L-shaped rig rendered with horizontal structure: infer --top runs tri-sgm on its three views
// and beats its L-R pair; what does not fit the layout is named.
TEST(Cli, AnLShapedRigRunsTriSgmOnItsThreeViewsAndWhatDoesNotFitIsNamed) {
  testing::TempDir dir;
  ASSERT_EQ(run_cli("synth --layout l-shaped --family shelves --count 1 --width 192 --height 144 "
                    "--baseline 0.1 --seed 3 --no-preview --out " +
                        dir.file("s"),
                    dir)
                .status,
            0);
  const std::string left = " --left " + dir.file("s/Left/000000.png"),
                    top = " --top " + dir.file("s/Top/000000.png"),
                    right = " --right " + dir.file("s/Right/000000.png"),
                    rig = " --rig " + dir.file("s/rig.json"),
                    gt = " --gt " + dir.file("s/Disparity/000000.pfm");
  const Result l_shaped =
      run_cli("infer" + left + top + right + rig + gt + " --out " + dir.file("o"), dir);
  ASSERT_EQ(l_shaped.status, 0) << l_shaped.output;
  for (const char* f : {"disparity.pfm", "confidence.pfm", "depth.pfm", "points.ply"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.file(std::string("o/") + f))) << f;
  }
  const Result pair = run_cli("infer" + left + right + gt + " --out " + dir.file("p"), dir);
  ASSERT_EQ(pair.status, 0) << pair.output;
  EXPECT_LT(printed_epe(l_shaped.output), 0.8 * printed_epe(pair.output))
      << l_shaped.output << pair.output;
  // eval reads the dataset as L-shaped (its rig.json): both pairs beat the wide one alone.
  const Result eval = run_cli("eval --method tri-sgm --ratio 2 --dataset carla --root " +
                                  dir.file("s") + " --list " + dir.file("s/train.txt"),
                              dir);
  ASSERT_EQ(eval.status, 0) << eval.output;
  const size_t at = eval.output.find("EPE tri_sgm ");
  ASSERT_NE(at, std::string::npos) << eval.output;
  std::istringstream scores(eval.output.substr(at + 12));
  double both = 0, wide = 0;
  std::string name;
  scores >> both >> name >> wide;
  EXPECT_EQ(name, "tri_sgm_wide");
  EXPECT_LT(both, 0.8 * wide) << eval.output;
  const auto refused = [&](const std::string& args, const std::string& message) {
    const Result r = run_cli("infer" + args + " --out " + dir.file("x"), dir);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  };
  refused(left + " --middle " + dir.file("s/Top/000000.png") + right + rig,
          "is L-shaped, but 000000 has no Top view (give it with --top");
  refused(left + top + " --middle " + dir.file("s/Top/000000.png") + right,
          "--top is an L-shaped rig's view, --middle an in-line rig's: give one");
  // The network turns the vertical pair's features by 90 degrees: the in-line weights run it.
  const Result net = run_cli("infer --method net" + left + top + right + rig + gt + " --weights " +
                                 testing::source_path("data/weights/tristereo_real.pt") +
                                 " --out " + dir.file("n"),
                             dir);
  ASSERT_EQ(net.status, 0) << net.output;
  EXPECT_LT(printed_epe(net.output), 100) << net.output;
  // Without --weights an L-shaped rig runs the weights fine-tuned on L-shaped rigs, which beat
  // the in-line ones on this held-out scene (measured 1.342 against 1.483 px in bf16, 1.342
  // against 1.481 in float32).
  const Result l_shaped_weights = run_cli(
      "infer --method net" + left + top + right + rig + gt + " --out " + dir.file("n2"), dir);
  ASSERT_EQ(l_shaped_weights.status, 0) << l_shaped_weights.output;
  EXPECT_NE(l_shaped_weights.output.find("L-shaped rigs: "), std::string::npos)
      << l_shaped_weights.output;
  EXPECT_LT(printed_epe(l_shaped_weights.output), printed_epe(net.output))
      << l_shaped_weights.output << net.output;
  refused(" --list " + dir.file("s/train.txt") + " --root " + dir.file("s") + top,
          "--top runs one sample");
  refused(" --method sgbm" + left + top + right + rig, "(--sgbm-pair wide)");
  // Streams: a list whose root's rig.json is L-shaped, and frames with top/, give each frame
  // the map of the single run.
  const Result list = run_cli("infer --dataset carla --root " + dir.file("s") + " --list " +
                                  dir.file("s/train.txt") + rig + " --out " + dir.file("l"),
                              dir);
  ASSERT_EQ(list.status, 0) << list.output;
  const cv::Mat single = read_pfm(dir.file("o/disparity.pfm"));
  EXPECT_EQ(cv::norm(read_pfm(dir.file("l/000000/disparity.pfm")), single, cv::NORM_INF), 0);
  for (const char* view : {"left", "top", "right"}) {
    std::filesystem::create_directories(dir.file(std::string("f/") + view));
    const std::string folder = view == std::string("left")  ? "Left"
                               : view == std::string("top") ? "Top"
                                                            : "Right";
    std::filesystem::copy_file(dir.file("s/" + folder + "/000000.png"),
                               dir.file(std::string("f/") + view + "/000000.png"));
  }
  const Result frames =
      run_cli("infer --frames " + dir.file("f") + rig + " --out " + dir.file("fo"), dir);
  ASSERT_EQ(frames.status, 0) << frames.output;
  EXPECT_EQ(cv::norm(read_pfm(dir.file("fo/000000/disparity.pfm")), single, cv::NORM_INF), 0);
  // A video per camera under an L-shaped rig: the second is Top; what the videos decode to gives
  // what it gives as frames.
  std::string videos;
  for (const char* view : {"left", "top", "right"}) {
    const std::string video = dir.file(std::string(view) + ".avi");
    const cv::Mat image = cv::imread(dir.file(std::string("f/") + view + "/000000.png"));
    cv::VideoWriter out(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, image.size());
    ASSERT_TRUE(out.isOpened());
    out.write(image);
    out.release();
    videos += " " + video;
    cv::Mat decoded;
    ASSERT_TRUE(cv::VideoCapture(video).read(decoded));
    std::filesystem::create_directories(dir.file(std::string("fv/") + view));
    cv::imwrite(dir.file(std::string("fv/") + view + "/frame_000000.png"), decoded);
  }
  const Result video = run_cli("infer --video" + videos + rig + " --out " + dir.file("vo"), dir);
  ASSERT_EQ(video.status, 0) << video.output;
  ASSERT_EQ(
      run_cli("infer --frames " + dir.file("fv") + rig + " --out " + dir.file("vf"), dir).status,
      0);
  EXPECT_EQ(cv::norm(read_pfm(dir.file("vo/frame_000000/disparity.pfm")),
                     read_pfm(dir.file("vf/frame_000000/disparity.pfm")), cv::NORM_INF),
            0);
  // An in-line rig's frames (middle/) under an L-shaped rig: refused naming the frame.
  std::filesystem::rename(dir.file("f/top"), dir.file("f/middle"));
  const Result in_line =
      run_cli("infer --frames " + dir.file("f") + rig + " --out " + dir.file("fo2"), dir);
  EXPECT_NE(in_line.status, 0);
  EXPECT_NE(in_line.output.find("is L-shaped, but 000000 has no Top view"), std::string::npos)
      << in_line.output;
}

// A rig's frames as one stream: the same files as each frame run by itself, for triples (the
// network) and pairs (tri-sgm); its frame rate in the JSON; a missing view named.
TEST(Cli, AStreamOfFramesWritesWhatTheFramesGiveOneByOne) {
  namespace fs = std::filesystem;
  testing::TempDir dir;
  synth_and_weights(dir, 3, 4);
  const std::vector<std::string> ids = {"000000", "000001", "000002"};
  for (const char* view : {"left", "middle", "right"}) {
    const std::string from = std::string(1, static_cast<char>(std::toupper(view[0]))) + (view + 1);
    fs::create_directories(dir.file(std::string("f/") + view));
    for (const std::string& id : ids) {
      fs::copy_file(dir.file("s/" + from + "/" + id + ".png"),
                    dir.file(std::string("f/") + view + "/" + id + ".png"));
    }
  }
  auto same_files = [&](const std::string& a, const std::string& b) {
    size_t n = 0;
    for (const auto& e : fs::directory_iterator(a)) {
      const std::string other = (fs::path(b) / e.path().filename()).string();
      EXPECT_EQ(testing::read_text(e.path().string()), testing::read_text(other)) << other;
      ++n;
    }
    return n;
  };
  for (const std::string method : {"net", "tri-sgm"}) {
    if (method == "tri-sgm") fs::remove_all(dir.file("f/middle"));  // stereo pairs
    const std::string common = (method == "net" ? " --weights " + dir.file("w.pt") : "") +
                               " --method " + method + " --maxdisp 32";
    Result r = run_cli("infer" + common + " --frames " + dir.file("f") + " --out " +
                           dir.file("stream_" + method) + " --json " + dir.file("stats.json"),
                       dir);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("frames/s"), std::string::npos) << r.output;
    const nlohmann::json stats = nlohmann::json::parse(testing::read_text(dir.file("stats.json")));
    EXPECT_EQ(stats["frames"], 3);
    EXPECT_GT(stats["frames_per_second"].get<double>(), 0);
    EXPECT_GT(stats["peak_memory_mb"].get<double>(), 0);
    for (const std::string& id : ids) {
      std::string views = " --left " + dir.file("f/left/" + id + ".png") + " --right " +
                          dir.file("f/right/" + id + ".png");
      if (method == "net") views += " --middle " + dir.file("f/middle/" + id + ".png");
      const std::string one = dir.file("one_" + method + "/" + id);
      r = run_cli("infer" + common + views + " --out " + one, dir);
      ASSERT_EQ(r.status, 0) << r.output;
      EXPECT_GE(same_files(one, dir.file("stream_" + method + "/" + id)), 3u) << method << id;
    }
  }
  fs::remove(dir.file("f/right/000001.png"));
  const Result r = run_cli("infer --method tri-sgm --maxdisp 32 --frames " + dir.file("f") +
                               " --out " + dir.file("broken"),
                           dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("f/right/000001.png: missing"), std::string::npos) << r.output;
}

// Requests on standard input: each answered by one JSON line on standard output, in order, with
// the files a run of that frame alone writes; a request that fails is answered with its error and
// the rest are served; the exit status then counts the failures.
TEST(Cli, RequestsOnStandardInputAreAnsweredOneALineAndABadOneDoesNotStopTheRest) {
  testing::TempDir dir;
  synth_and_weights(dir, 3, 5);
  auto views = [&](const std::string& id, bool middle) {
    return dir.file("s/Left/" + id + ".png") + " " +
           (middle ? dir.file("s/Middle/" + id + ".png") + " " : "") +
           dir.file("s/Right/" + id + ".png");
  };
  const nlohmann::json by_json = {{"left", dir.file("s/Left/000001.png")},
                                  {"middle", dir.file("s/Middle/000001.png")},
                                  {"right", dir.file("s/Right/000001.png")},
                                  {"id", "cam_b"}};
  std::ofstream(dir.file("requests.txt")) << views("000000", true) << "\n\n# a comment\n"
                                          << by_json.dump() << "\n"
                                          << dir.file("nope.png") << " a b\nonly_one.png\n"
                                          << views("000002", false) << "\n";
  const std::string common = " --method net --weights " + dir.file("w.pt") + " --maxdisp 32";
  const int status = std::system((std::string(TRISTEREO_BINARY) + " infer" + common +
                                  " --stdin --out " + dir.file("served") + " --json " +
                                  dir.file("stats.json") + " <" + dir.file("requests.txt") + " >" +
                                  dir.file("replies.txt") + " 2>" + dir.file("log.txt"))
                                     .c_str());
  const std::string log = testing::read_text(dir.file("log.txt"));
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 1) << log;
  EXPECT_NE(log.find("2 of 5 requests failed"), std::string::npos) << log;
  std::vector<nlohmann::json> replies;
  std::stringstream lines(testing::read_text(dir.file("replies.txt")));
  for (std::string line; std::getline(lines, line);) replies.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(replies.size(), 5u) << log;
  const std::vector<int> line_numbers = {1, 4, 5, 6, 7};
  const std::vector<std::string> ids = {"000000", "cam_b", "000002", "000003", "000004"};
  for (size_t k = 0; k < replies.size(); ++k) {
    EXPECT_EQ(replies[k]["line"], line_numbers[k]) << replies[k];
    EXPECT_EQ(replies[k]["id"], ids[k]) << replies[k];
    EXPECT_EQ(replies[k].contains("error"), k == 2 || k == 3) << replies[k];
  }
  EXPECT_NE(replies[2]["error"].get<std::string>().find("nope.png"), std::string::npos);
  EXPECT_NE(replies[3]["error"].get<std::string>().find("stdin:6: 1 path(s)"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(testing::read_text(dir.file("stats.json")))["failed"], 2);
  // Each served frame's files are those of the frame run alone.
  const std::vector<std::pair<std::string, std::string>> alone = {
      {"000000", views("000000", true)},
      {"cam_b", views("000001", true)},
      {"000004", views("000002", false)}};
  for (size_t k = 0; k < alone.size(); ++k) {
    std::stringstream in(alone[k].second);
    std::string l, m, r;
    in >> l >> m >> r;
    const std::string args = r.empty() ? " --left " + l + " --right " + m
                                       : " --left " + l + " --middle " + m + " --right " + r;
    const Result one = run_cli("infer" + common + args + " --out " + dir.file("one"), dir);
    ASSERT_EQ(one.status, 0) << one.output;
    const nlohmann::json& reply = replies[k == 2 ? 4 : k];
    EXPECT_GE(reply["files"].size(), 3u) << reply;
    for (const auto& file : reply["files"]) {
      const std::string name = std::filesystem::path(file.get<std::string>()).filename();
      EXPECT_EQ(testing::read_text(file.get<std::string>()),
                testing::read_text(dir.file("one/" + name)))
          << file;
    }
  }
}

// A server outlives bad requests: bytes that are not UTF-8, a NUL, an id served already and a
// line too long are each answered with an error naming the line, and the requests after them
// are served; an --out that cannot be a folder is refused before the first request.
TEST(Cli, RequestsThatAreNotTextOrRepeatAnIdAreAnsweredWithErrorsAndTheServerGoesOn) {
  testing::TempDir dir;
  synth_and_weights(dir, 1, 5);
  const std::string views = dir.file("s/Left/000000.png") + " " + dir.file("s/Right/000000.png");
  const nlohmann::json named = {{"left", dir.file("s/Left/000000.png")},
                                {"right", dir.file("s/Right/000000.png")},
                                {"id", "cam"}};
  std::ofstream(dir.file("requests.txt")) << views << "\n"
                                          << dir.file("caf\xE9.png") << " r.png\n"
                                          << std::string("l.png\0.png r.png", 17) << "\n"
                                          << named.dump() << "\n"
                                          << named.dump() << "\n"
                                          << std::string(70000, 'x') << "\n"
                                          << views << "\n";
  const std::string command = std::string(TRISTEREO_BINARY) +
                              " infer --method sgbm --sgbm-pair wide --maxdisp 32 --stdin --out ";
  const int status = std::system((command + dir.file("served") + " <" + dir.file("requests.txt") +
                                  " >" + dir.file("replies.txt") + " 2>" + dir.file("log.txt"))
                                     .c_str());
  const std::string log = testing::read_text(dir.file("log.txt"));
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 1) << log;
  EXPECT_NE(log.find("4 of 7 requests failed"), std::string::npos) << log;
  std::vector<nlohmann::json> replies;
  std::stringstream lines(testing::read_text(dir.file("replies.txt")));
  for (std::string line; std::getline(lines, line);) replies.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(replies.size(), 7u) << log;
  const std::vector<std::string> errors = {"",
                                           "stdin:2: byte 0xE9",
                                           "stdin:3: a NUL byte at column 6",
                                           "",
                                           "stdin:5: id \"cam\" was served already (line 4)",
                                           "stdin:6: a line of more than 65536 bytes",
                                           ""};
  for (size_t k = 0; k < replies.size(); ++k) {
    EXPECT_EQ(replies[k]["line"], k + 1) << replies[k];
    if (errors[k].empty()) {
      EXPECT_FALSE(replies[k].contains("error")) << replies[k];
    } else {
      EXPECT_NE(replies[k]["error"].get<std::string>().find(errors[k]), std::string::npos)
          << replies[k];
    }
  }
  // --out a file: refused before a request is read.
  std::ofstream(dir.file("a_file")) << "x";
  const int refused = std::system((command + dir.file("a_file") + " </dev/null >" +
                                   dir.file("replies2.txt") + " 2>" + dir.file("log2.txt"))
                                      .c_str());
  const std::string log2 = testing::read_text(dir.file("log2.txt"));
  EXPECT_EQ(WEXITSTATUS(refused), 1) << log2;
  EXPECT_NE(log2.find("a_file: cannot create the output folder"), std::string::npos) << log2;
  EXPECT_EQ(log2.find("serving requests"), std::string::npos) << log2;
}

// A rendered drive: eval --sequence reports each method's flicker (none without --sequence), and
// --seed-range is taken by a sequence's evaluation and a stream, refused for one sample.
// bench --processes: this binary as whole infer processes, a stream and a served request, per
// input and method, in its JSON.
TEST(Cli, BenchTimesWholeProcessesAStreamAndRequests) {
  testing::TempDir dir;
  const Result r = run_cli(
      "--threads 2 bench --no-network --no-python --processes sgbm --runs 1 --frames 2 --json " +
          dir.file("bench.json"),
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(testing::read_text(dir.file("bench.json")));
  ASSERT_EQ(j["processes"].size(), 2u) << r.output;
  EXPECT_EQ(j["processes"][0]["input"], "KITTI pair 1242x375");
  EXPECT_EQ(j["processes"][1]["input"], "triple 640x480");
  for (const auto& e : j["processes"]) {
    EXPECT_EQ(e["method"], "sgbm");
    EXPECT_EQ(e["stream_frames"], 2);
    EXPECT_EQ(e["maxdisp"], 128);
    // Times, measured (their ratios are the bench's to report, not a test's to hold: one run on
    // a loaded machine may put a frame's work above a process's start and work).
    EXPECT_GT(e["single_image_s"].get<double>(), 0);
    EXPECT_GT(e["stream_compute_s_per_frame"].get<double>(), 0);
    EXPECT_GT(e["request_round_trip_s"].get<double>(), 0);
    EXPECT_GT(e["stream_peak_memory_mb"].get<double>(), 10);
  }
  EXPECT_NE(r.output.find("| triple 640x480 | sgbm |"), std::string::npos) << r.output;
  const Result bad = run_cli("bench --no-network --no-python --processes nonsense", dir);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("nonsense"), std::string::npos) << bad.output;
}

// --middlebury-views 1,2,5 is a rig of ratio 4 for every method: the network and tri-sgm give
// what they give with --ratio 4 named beside it (without the views' ratio the network would run
// at the weights' own, 2).
TEST(Cli, MiddleburyViewsRunEveryMethodAtTheirRatio) {
  const std::string data = testing::source_path("../shared/data");
  if (!std::filesystem::is_directory(data + "/middlebury2005/Art")) {
    GTEST_SKIP() << data << "/middlebury2005/Art is not here";
  }
  testing::TempDir dir;
  std::ofstream(dir.file("sets.txt")) << "middlebury2005/Art\n";
  const std::string eval = "eval --dataset middlebury --root " + data + " --list " +
                           dir.file("sets.txt") +
                           " --middlebury-views 1,2,5 --resize 0.25 --upscale-target 0 --method "
                           "net tri-sgm --matcher-range 32 --json ";
  auto scores = [&](const std::string& args, const std::string& json) {
    const Result r = run_cli(eval + dir.file(json) + args, dir);
    EXPECT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = nlohmann::json::parse(testing::read_text(dir.file(json)));
    return std::pair{j["net"]["mean/img"]["epe"].get<double>(),
                     j["tri_sgm"]["mean/img"]["epe"].get<double>()};
  };
  const auto views = scores("", "views.json");
  const auto named = scores(" --ratio 4", "named.json");
  EXPECT_EQ(views.first, named.first);
  EXPECT_EQ(views.second, named.second);
}

TEST(Cli, ASequenceIsScoredForFlickerAndAStreamMaySeedItsRange) {
  testing::TempDir dir;
  ASSERT_EQ(
      run_cli("synth --no-preview --out " + dir.file("s") +
                  " --count 3 --height 48 --width 96 --seed 4 --split 0 --sequence --step 0.3",
              dir)
          .status,
      0);
  const std::string eval = "eval --dataset carla --root " + dir.file("s") + " --list " +
                           dir.file("s/test.txt") + " --method tri-sgm --matcher-range 32";
  Result r = run_cli(eval + " --sequence --seed-range --json " + dir.file("seq.json"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("flicker "), std::string::npos) << r.output;
  const nlohmann::json j = nlohmann::json::parse(testing::read_text(dir.file("seq.json")));
  EXPECT_GT(j["tri_sgm"]["flicker"]["pixels"].get<int64_t>(), 1000);
  EXPECT_GE(j["tri_sgm"]["flicker"]["mean"].get<double>(), 0);
  r = run_cli(eval + " --json " + dir.file("plain.json"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(
      nlohmann::json::parse(testing::read_text(dir.file("plain.json")))["tri_sgm"].contains(
          "flicker"));
  r = run_cli(eval + " --seed-range", dir);  // a range seeded by samples that are no sequence
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--seed-range requires --sequence"), std::string::npos) << r.output;
  const std::string views = " --left " + dir.file("s/Left/000000.png") + " --middle " +
                            dir.file("s/Middle/000000.png") + " --right " +
                            dir.file("s/Right/000000.png");
  r = run_cli(
      "infer --method tri-sgm --maxdisp 32 --seed-range" + views + " --out " + dir.file("one"),
      dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--seed-range is for a stream's frames"), std::string::npos) << r.output;
  r = run_cli("infer --method tri-sgm --maxdisp 32 --seed-range --list " + dir.file("s/test.txt") +
                  " --root " + dir.file("s") + " --out " + dir.file("stream"),
              dir);
  EXPECT_EQ(r.status, 0) << r.output;
}

// A training run resumed from its own checkpoint writes that checkpoint again: the file it read is
// the run's own to replace, not an input the output guard protects.
TEST(Cli, ATrainingRunResumesFromItsOwnCheckpointAndWritesItAgain) {
  testing::TempDir dir;
  const nlohmann::json recipe = {
      {"output", dir.file("run")},
      {"variant", "pre_hg_ga"},
      {"maxdisp", 32},
      {"seed", 1},
      {"checkpoint_every", 1},
      {"log_every", 1},
      {"stages",
       {{{"name", "s"},
         {"kind", "supervised"},
         {"dataset", {{"kind", "synthetic"}, {"count", 2}, {"height", 32}, {"width", 64}}},
         {"epochs", 1},
         {"lr", 0.001},
         {"crop", {32, 64}},
         {"batch", 1},
         {"max_steps_per_epoch", 2}}}}};
  std::ofstream(dir.file("recipe.json")) << recipe.dump();
  Result r =
      run_cli("--threads 2 train --config " + dir.file("recipe.json") + " --max-steps 1", dir);
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_cli("--threads 2 train --config " + dir.file("recipe.json") + " --resume " +
                  dir.file("run/checkpoint_last.pt"),
              dir);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("resumed from"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("run/final.pt"))) << r.output;
}

// --shard K/N: the N parts of a stream or an evaluation cover each sample once; eval --merge of
// the parts' --out folders prints and writes what one process over all the samples gives.
TEST(Cli, ShardsOfAStreamAndOfAnEvaluationMakeUpTheWholeRun) {
  namespace fs = std::filesystem;
  testing::TempDir dir;
  ASSERT_EQ(run_cli("synth --no-preview --out " + dir.file("s") +
                        " --count 5 --height 48 --width 96 --seed 8 --split 0",
                    dir)
                .status,
            0);
  const std::string list = " --list " + dir.file("s/test.txt") + " --root " + dir.file("s");
  std::set<std::string> served;
  for (int k = 1; k <= 3; ++k) {
    const std::string out = dir.file("infer_" + std::to_string(k));
    const Result r = run_cli("infer --method sgbm --maxdisp 32" + list + " --shard " +
                                 std::to_string(k) + "/3 --out " + out,
                             dir);
    ASSERT_EQ(r.status, 0) << r.output;
    for (const auto& e : fs::directory_iterator(out)) {
      EXPECT_TRUE(served.insert(e.path().filename().string()).second) << e.path() << " twice";
    }
  }
  EXPECT_EQ(served.size(), 5u);
  const std::string eval =
      "eval --dataset carla" + list + " --method tri-sgm sgbm --matcher-range 32";
  Result r = run_cli(
      eval + " --json " + dir.file("whole.json") + " --report " + dir.file("whole.html"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  std::string dirs;
  for (int k : {2, 3, 1}) {  // any order
    const std::string out = dir.file("eval_" + std::to_string(k));
    r = run_cli(eval + " --shard " + std::to_string(k) + "/3 --out " + out, dir);
    ASSERT_EQ(r.status, 0) << r.output;
    dirs += " " + out;
  }
  r = run_cli("eval --merge" + dirs + " --json " + dir.file("merged.json") + " --out " +
                  dir.file("merged") + " --report " + dir.file("merged.html"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  // The page one process writes, from the images and scores the shards wrote.
  EXPECT_EQ(testing::read_text(dir.file("merged.html")),
            testing::read_text(dir.file("whole.html")));
  nlohmann::json whole = nlohmann::json::parse(testing::read_text(dir.file("whole.json"))),
                 merged = nlohmann::json::parse(testing::read_text(dir.file("merged.json")));
  // The same keys and values, the methods' times apart; the pooled sparsification's level sums
  // are added in another order (within 1e-12).
  for (auto* j : {&whole, &merged}) {
    for (auto& [name, m] : j->items()) {
      if (m.is_object()) m.erase("seconds_per_image");
    }
  }
  const nlohmann::json diff = nlohmann::json::diff(whole, merged);
  for (const auto& d : diff) {
    const std::string path = d["path"];
    ASSERT_NE(path.find("sparsification_all"), std::string::npos) << d;
    const double a = whole[nlohmann::json::json_pointer(path)].get<double>();
    EXPECT_NEAR(d["value"].get<double>(), a, 1e-12 * std::max(1.0, std::abs(a))) << path;
  }
  EXPECT_EQ(whole["tri_sgm"]["samples"].size(), 5u);
  EXPECT_EQ(testing::read_text(dir.file("merged/per_image.csv")).size() > 100, true);
  // A shard missing or given twice, and a --shard out of range, are errors naming them.
  r = run_cli("eval --merge " + dir.file("eval_1") + " " + dir.file("eval_3"), dir);
  EXPECT_NE(r.output.find("shard 2/3 is missing"), std::string::npos) << r.output;
  r = run_cli("eval --merge " + dir.file("eval_1") + " " + dir.file("eval_1") + " " +
                  dir.file("eval_2") + " " + dir.file("eval_3"),
              dir);
  EXPECT_NE(r.output.find("shard 1 again"), std::string::npos) << r.output;
  r = run_cli("infer --method sgbm" + list + " --shard 4/3 --out " + dir.file("x"), dir);
  EXPECT_NE(r.output.find("--shard '4/3': expected K/N"), std::string::npos) << r.output;
}

TEST(Cli, AVideoStreamGivesWhatItsDecodedFramesGiveAsFrames) {
  namespace fs = std::filesystem;
  testing::TempDir dir;
  ASSERT_EQ(run_cli("synth --no-preview --out " + dir.file("s") +
                        " --count 2 --height 48 --width 96 --seed 6",
                    dir)
                .status,
            0);
  // One MJPG video per camera from the rendered views; the frames it decodes, as --frames.
  std::string videos;
  for (const char* view : {"Left", "Middle", "Right"}) {
    const std::string video = dir.file(std::string(view) + ".avi");
    cv::VideoWriter out(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(96, 48));
    ASSERT_TRUE(out.isOpened());
    for (const char* id : {"000000", "000001"}) {
      out.write(cv::imread(dir.file("s/" + std::string(view) + "/" + id + ".png")));
    }
    out.release();
    videos += " " + video;
    std::string folder = view;
    folder[0] = static_cast<char>(std::tolower(folder[0]));
    fs::create_directories(dir.file("f/" + folder));
    cv::VideoCapture in(video);
    cv::Mat frame;
    for (int k = 0; in.read(frame); ++k) {
      cv::imwrite(dir.file(fmt::format("f/{}/frame_{:06d}.png", folder, k)), frame);
    }
  }
  const std::string common = " --method tri-sgm --maxdisp 32 --no-png --no-color";
  Result r = run_cli("infer" + common + " --video" + videos + " --out " + dir.file("v"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2 frames"), std::string::npos) << r.output;
  r = run_cli("infer" + common + " --frames " + dir.file("f") + " --out " + dir.file("p"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* id : {"frame_000000", "frame_000001"}) {
    EXPECT_EQ(testing::read_text(dir.file(std::string("v/") + id + "/disparity.pfm")),
              testing::read_text(dir.file(std::string("p/") + id + "/disparity.pfm")))
        << id;
  }
  r = run_cli("infer" + common + " --video " + dir.file("Left.avi") + " " + dir.file("nope.avi") +
                  " --out " + dir.file("x"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("nope.avi: no such video file"), std::string::npos) << r.output;
}

TEST(Cli, HintsFromAFileOrTriSgmGuideTheNetworkAndBadOnesAreNamed) {
  testing::TempDir dir;
  ASSERT_EQ(run_cli("synth --no-preview --out " + dir.file("s") +
                        " --count 1 --height 48 --width 96 --seed 2",
                    dir)
                .status,
            0);
  const std::string views = " --left " + dir.file("s/Left/000000.png") + " --middle " +
                            dir.file("s/Middle/000000.png") + " --right " +
                            dir.file("s/Right/000000.png") +
                            " --method net --matcher-agreement 0 --upscale-target 0 --no-ply "
                            "--no-color";
  // A LiDAR-like file: the truth on every fifth row.
  cv::Mat truth = read_pfm(dir.file("s/Disparity/000000.pfm"));
  cv::Mat hints = cv::Mat::zeros(truth.size(), CV_32F);
  for (int y = 0; y < truth.rows; y += 5) truth.row(y).copyTo(hints.row(y));
  write_pfm(dir.file("hints.pfm"), hints);
  write_pfm(dir.file("small.pfm"), cv::Mat::zeros(10, 10, CV_32F));
  Result r = run_cli("infer" + views + " --hints none --out " + dir.file("none"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_cli("infer" + views + " --hints " + dir.file("hints.pfm") + " --out " + dir.file("f"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_cli("infer" + views + " --hints tri-sgm --out " + dir.file("t"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat none = read_pfm(dir.file("none/disparity.pfm"));
  EXPECT_GT(cv::norm(read_pfm(dir.file("f/disparity.pfm")), none, cv::NORM_INF), 0.1);
  EXPECT_GT(cv::norm(read_pfm(dir.file("t/disparity.pfm")), none, cv::NORM_INF), 0.1);
  r = run_cli("infer" + views + " --hints " + dir.file("small.pfm") + " --out " + dir.file("b"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("small.pfm: hints of 10x10 for a Left view of 96x48"), std::string::npos)
      << r.output;
  const std::string sgbm = views.substr(0, views.find(" --method net"));
  r = run_cli("infer --method sgbm" + sgbm + " --hints tri-sgm --out " + dir.file("b"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--hints guides the network"), std::string::npos) << r.output;
  r = run_cli("infer --method net --list " + dir.file("s/train.txt") + " --root " + dir.file("s") +
                  " --hints " + dir.file("hints.pfm") + " --out " + dir.file("b"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--hints FILE is for one sample"), std::string::npos) << r.output;
  r = run_cli("infer" + views + " --hints tri-sgm --hint-min-confidence 2 --out " + dir.file("b"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--hint-min-confidence"), std::string::npos) << r.output;
  // eval: ground-truth hints of a density, and a source it does not know.
  r = run_cli(
      "eval --dataset carla --root " + dir.file("s") + " --list " + dir.file("s/train.txt") +
          " --hints ground-truth --hint-density 0.2 --upscale-target 0 --matcher-agreement 0",
      dir);
  EXPECT_EQ(r.status, 0) << r.output;
  r = run_cli("eval --dataset carla --root " + dir.file("s") + " --list " +
                  dir.file("s/train.txt") + " --hints lidar",
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("unknown source 'lidar'"), std::string::npos) << r.output;
}

TEST(Cli, PairWeightsRunTheStereoPairsAndNotTheTriples) {
  testing::TempDir dir;
  ASSERT_EQ(run_cli("synth --no-preview --out " + dir.file("s") +
                        " --count 1 --height 48 --width 96 --seed 3",
                    dir)
                .status,
            0);
  ASSERT_EQ(
      run_cli("export --format checkpoint --maxdisp 32 --out " + dir.file("w.pt"), dir).status, 0);
  ASSERT_EQ(
      run_cli("export --weights " + testing::source_path("data/weights/tristereo_small_cpu.pt") +
                  " --format checkpoint --maxdisp 32 --out " + dir.file("w2.pt"),
              dir)
          .status,
      0);
  const std::string left = " --left " + dir.file("s/Left/000000.png");
  const std::string right = " --right " + dir.file("s/Right/000000.png");
  const std::string middle = " --middle " + dir.file("s/Middle/000000.png");
  auto infer = [&](const std::string& args, const std::string& out) {
    const Result r = run_cli("infer --method net " + args + " --out " + dir.file(out), dir);
    EXPECT_EQ(r.status, 0) << r.output;
    return read_pfm(dir.file(out + "/disparity.pfm"));
  };
  const cv::Mat pair_w = infer("--weights " + dir.file("w.pt") + left + right, "a");
  const cv::Mat pair_w2 = infer("--weights " + dir.file("w2.pt") + left + right, "b");
  ASSERT_GT(cv::norm(pair_w, pair_w2, cv::NORM_INF), 0.1);  // the two weights differ here
  const std::string both = "--weights " + dir.file("w.pt") + " --pair-weights " + dir.file("w2.pt");
  EXPECT_EQ(cv::norm(infer(both + left + right, "c"), pair_w2, cv::NORM_INF), 0);
  EXPECT_EQ(
      cv::norm(infer(both + left + middle + right, "d"),
               infer("--weights " + dir.file("w.pt") + left + middle + right, "e"), cv::NORM_INF),
      0);
  EXPECT_EQ(cv::norm(infer("--pair-weights none --weights " + dir.file("w.pt") + left + right, "f"),
                     pair_w, cv::NORM_INF),
            0);
  const Result r = run_cli("infer --method net --pair-weights " + dir.file("missing.pt") + left +
                               right + " --out " + dir.file("g"),
                           dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--pair-weights"), std::string::npos) << r.output;
}

TEST(Cli, EvalAndInferRunTheClassicalMatchersOnTheSamePixelsAsTheNetwork) {
  testing::TempDir dir;
  const std::string tsukuba = testing::source_path("data/samples/middlebury2001");
  ASSERT_EQ(run_cli("export --format checkpoint --fp16 --maxdisp 32 --out " + dir.file("w.pt"), dir)
                .status,
            0);
  Result r = run_cli("eval --dataset middlebury --root " + tsukuba + " --weights " +
                         dir.file("w.pt") + " --method net sgbm --json " + dir.file("m.json") +
                         " --report " + dir.file("report.html"),
                     dir);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir.file("m.json"));
  const auto j = nlohmann::json::parse(in);
  // The report's summary rows are the JSON's means over images, and it embeds every view.
  const std::string page = testing::read_text(dir.file("report.html"));
  for (const char* method : {"net", "sgbm_wide", "sgbm_narrow"}) {
    const std::string row = fmt::format("<tr class=\"method\"><td>{}</td><td>{:.3f}</td>", method,
                                        j[method]["mean/img"]["epe"].get<double>());
    EXPECT_NE(page.find(row), std::string::npos) << row;
  }
  size_t images = 0;
  for (size_t at = page.find("<img src=\"data:image/png;base64,"); at != std::string::npos;
       at = page.find("<img src=\"data:image/png;base64,", at + 1)) {
    ++images;
  }
  EXPECT_EQ(images, 1u + 2 * 3);  // Tsukuba's Left view, disparity and error per method
  // One pixel set for all methods (the weights' maxdisp 32 bounds it), SGBM's pairs both there.
  const int64_t pixels = j["net"]["all"]["pixels"].get<int64_t>();
  EXPECT_GT(pixels, 50000);
  EXPECT_EQ(j["sgbm_wide"]["all"]["pixels"].get<int64_t>(), pixels);
  EXPECT_EQ(j["sgbm_narrow"]["all"]["pixels"].get<int64_t>(), pixels);
  EXPECT_LT(j["sgbm_narrow"]["mean/img"]["epe"].get<double>(), 2.0);
  EXPECT_EQ(j["sgbm_best"], "sgbm_narrow");
  // The network's confidence ranks its errors: its sparsification area lies between the
  // oracle's and the plain EPE (all pixels kept); SGBM has none.
  const auto& sp = j["net"]["sparsification"];
  EXPECT_LE(sp["oracle_area"].get<double>(), sp["area"].get<double>());
  EXPECT_EQ(sp["curve"].back()["epe"].get<double>(), sp["curve"].back()["oracle"].get<double>());
  EXPECT_FALSE(j["sgbm_narrow"].contains("sparsification"));
  // All pixels pooled: every pixel kept is the "all" EPE; with one image, its own curve (up to
  // the pool's confidence levels).
  const auto& pooled = j["net"]["sparsification_all"];
  EXPECT_NEAR(pooled["curve"].back()["epe"].get<double>(), j["net"]["all"]["epe"].get<double>(),
              1e-3);
  EXPECT_NEAR(pooled["area"].get<double>(), sp["area"].get<double>(), 1e-2);
  EXPECT_FALSE(j["sgbm_narrow"].contains("sparsification_all"));
  // Scoring only confident pixels reports their share.
  r = run_cli("eval --dataset middlebury --root " + tsukuba + " --weights " + dir.file("w.pt") +
                  " --min-confidence 0.5 --json " + dir.file("c.json"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream cin(dir.file("c.json"));
  const auto cj = nlohmann::json::parse(cin);
  EXPECT_LE(cj["net"]["kept_percent"].get<double>(), 100.0);
  EXPECT_LE(cj["net"]["all"]["pixels"].get<int64_t>(), pixels);
  // Pair mode: only the wide pair exists.
  r = run_cli("eval --dataset middlebury --root " + tsukuba + " --method sgbm --pair-mode --json " +
                  dir.file("p.json"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream pin(dir.file("p.json"));
  EXPECT_FALSE(nlohmann::json::parse(pin).contains("sgbm_narrow"));
  // --resize 0.5 scores a quarter of the pixels; a factor out of range is refused.
  r = run_cli("eval --dataset middlebury --root " + tsukuba +
                  " --method sgbm --resize 0.5 --json " + dir.file("h.json"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream hin(dir.file("h.json"));
  const auto hj = nlohmann::json::parse(hin);
  EXPECT_EQ(hj["resize"].get<double>(), 0.5);
  EXPECT_NEAR(hj["sgbm_wide"]["all"]["pixels"].get<double>() / pixels, 0.25, 0.01);
  r = run_cli("eval --dataset middlebury --root " + tsukuba + " --method sgbm --resize 0", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--resize"), std::string::npos) << r.output;
  const std::string views = " --left " + tsukuba + "/tsukuba/scene1.row3.col3.png --middle " +
                            tsukuba + "/tsukuba/scene1.row3.col4.png --right " + tsukuba +
                            "/tsukuba/scene1.row3.col5.png";
  r = run_cli("infer --method sgbm --maxdisp 64" + views + " --gt " + tsukuba +
                  "/tsukuba/truedisp.row3.col3.pgm --gt-scale 8 --out " + dir.file("o"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("o/disparity.pfm")));
  EXPECT_NE(r.output.find("EPE"), std::string::npos) << r.output;
  // The network writes its confidence too; --min-confidence writes the rest as unknown (0).
  r = run_cli("infer --method net --weights " + dir.file("w.pt") + views +
                  " --min-confidence 0.99 --out " + dir.file("n"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat conf = read_pfm(dir.file("n/confidence.pfm"));
  ASSERT_FALSE(conf.empty());
  const cv::Mat disp = read_pfm(dir.file("n/disparity.pfm"));
  EXPECT_EQ(cv::countNonZero((conf < 0.99) & (disp != 0)), 0);
  // The network's disparity is refined by default: --refine-radius 0 gives the network's own
  // output, another disparity with the same confidence; a radius out of range is refused.
  ASSERT_EQ(run_cli("infer --method net --weights " + dir.file("w.pt") + views + " --out " +
                        dir.file("r1"),
                    dir)
                .status,
            0);
  r = run_cli("infer --method net --weights " + dir.file("w.pt") + views +
                  " --refine-radius 0 --out " + dir.file("r0"),
              dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(cv::norm(read_pfm(dir.file("r0/disparity.pfm")), read_pfm(dir.file("r1/disparity.pfm")),
                     cv::NORM_L1),
            0);
  EXPECT_EQ(cv::norm(read_pfm(dir.file("r0/confidence.pfm")),
                     read_pfm(dir.file("r1/confidence.pfm")), cv::NORM_INF),
            0);
  r = run_cli("infer --method net --weights " + dir.file("w.pt") + views +
                  " --refine-radius -1 --out " + dir.file("bad"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--refine-radius"), std::string::npos) << r.output;
  r = run_cli("infer --method net --weights " + dir.file("w.pt") + views +
                  " --matcher-agreement 20 --out " + dir.file("bad"),
              dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--matcher-agreement"), std::string::npos) << r.output;
  r = run_cli("infer --method sgbm --min-confidence 0.5" + views + " --out " + dir.file("s2"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("needs a method with a confidence"), std::string::npos) << r.output;
  // tri-sgm writes its confidence beside the disparity; holes stay 0 unless --fill.
  r = run_cli("infer --method tri-sgm --maxdisp 32" + views + " --out " + dir.file("t"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("t/confidence.pfm")));
  r = run_cli("infer --method tri-sgm --views all" + views + " --out " + dir.file("bad"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("'all'"), std::string::npos) << r.output;
  // tri-sgm's settings reach the matcher (each changes the disparity), and a value out of range
  // is refused naming its flag.
  auto changes_disparity = [&](const std::string& settings, const std::string& out) {
    const Result t = run_cli(
        "infer --method tri-sgm --maxdisp 32 " + settings + views + " --out " + dir.file(out), dir);
    ASSERT_EQ(t.status, 0) << t.output;
    EXPECT_GT(cv::norm(read_pfm(dir.file(out + "/disparity.pfm")),
                       read_pfm(dir.file("t/disparity.pfm")), cv::NORM_L1),
              0)
        << settings;
  };
  auto refused = [&](const std::string& flag, const std::string& value) {
    const Result t = run_cli(
        "infer --method tri-sgm " + flag + " " + value + views + " --out " + dir.file("bad"), dir);
    EXPECT_NE(t.status, 0);
    EXPECT_NE(t.output.find(flag), std::string::npos) << t.output;
  };
  changes_disparity("--intensity-weight 2 --tri-sgm-p1 20", "ti");
  refused("--intensity-weight", "-1");
  changes_disparity("--gradient-weight 0", "tg");
  refused("--gradient-cap", "0");
  changes_disparity("--tri-sgm-median 0", "tm");
  refused("--tri-sgm-median", "4");
  changes_disparity("--tri-sgm-median 3 --tri-sgm-median-sigma 0", "tp");
  refused("--tri-sgm-median-span", "-1");
  r = run_cli("eval --dataset middlebury --root " + tsukuba + " --method sgbx", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("sgbx"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace tristereo
