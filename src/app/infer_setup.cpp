// infer's steps between its options and the runs (app/infer_options.h); compiled into the full
// tool and, with TRISTEREO_CLASSICAL_FRONT, into the classical front end (app/hand_over.h).

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "app/hand_over.h"
#include "app/infer_options.h"
#include "core/clock.h"
#include "core/error.h"
#include "data/image_io.h"
#include "infer/cost_network_file.h"
#include "infer/guide_hints.h"
#ifndef TRISTEREO_CLASSICAL_FRONT  // the full tool's: the network, the metrics, videos
#include "data/batch.h"
#include "data/video_frames.h"
#include "infer/network_method.h"
#include "infer/predictor.h"
#include "metrics/disparity_metrics.h"
#include "model/precision.h"
#endif

namespace fs = std::filesystem;

namespace tristereo::app {

RunOptions run_options(const InferOptions& o) {
  RunOptions run = o.run;
  run.rig_name = rig_file(o);
  run.ratio = o.network.rig_ratio();
  return run;
}

#ifndef TRISTEREO_CLASSICAL_FRONT
namespace {

// The network a run uses: --weights or the bundled ones; each sample carries its rig's ratio.
std::unique_ptr<DisparityMethod> make_network_method(const InferOptions& o) {
  NetworkOptions options = o.network;
  if (options.weights.empty()) options.weights = bundled_weights_path();
  const Precision p = parse_precision(o.precision);
  spdlog::debug("precision {}{}", precision_name(p), o.precision == "auto" ? " (auto)" : "");
  return network_method(std::make_shared<Predictor>(make_network(options), p,
                                                    predictor_settings(o.predictor, o.hints),
                                                    deployment_networks_of(o.network)));
}

}  // namespace

void report_metrics(const cv::Mat& disparity, const DisparityMap& gt, double maxdisp,
                    const std::string& name, const std::string& gt_name) {
  const torch::Tensor p = map_to_tensor(disparity), g = map_to_tensor(gt.value),
                      v = map_to_tensor(gt.valid);
  const DisparityMetrics m = finalize(measure_disparity(p, g, v, maxdisp).all);
  if (m.pixels == 0) {  // its metrics would read 0 px over 0 pixels
    throw Error(fmt::format(
        "{}: no ground-truth pixel with 0 < d < {:g} to score (an empty or unreadable disparity "
        "file, a wrong --gt-scale, or --min-confidence keeping none)",
        gt_name, maxdisp));
  }
  std::cout << fmt::format(
      "{}: EPE {:.3f} px, D1 {:.2f} %, px-1 {:.2f} %, MRE {:.4f}, "
      "px-re-1 {:.2f} % over {} ground-truth pixels\n",
      name, m.epe, m.d1, m.px1, m.mre, m.pxre1, m.pixels);
}
#else
namespace {

std::unique_ptr<DisparityMethod> make_network_method(const InferOptions&) {
  hand_over_to_full_tool("--method net");
}

}  // namespace

void report_metrics(const cv::Mat&, const DisparityMap&, double, const std::string&,
                    const std::string&) {
  hand_over_to_full_tool("--gt (the metrics)");
}

// The classical front end has neither the network nor the metrics (LibTorch), nor ROS nor video
// decoding: run_infer hands the command line to the full tool before any work.
std::string needs_full_tool(const InferOptions& o) {
  if (!method_info(o.method.method).classical) return "--method net";
  if (!o.gt.empty()) return "--gt (the metrics)";
  if (!o.bag.empty()) return "--bag";
  // OpenCV's video decoding loads ffmpeg and GStreamer: a tenth of a second of every start-up.
  if (!o.video.empty()) return "--video";
  return "";
}
#endif

std::unique_ptr<DisparityMethod> make_method(const InferOptions& o) {
  if (o.run.seed_range && !method_info(o.method.method).classical) {
    throw Error("--seed-range is for the classical methods (sgbm, tri-sgm), not net");
  }
  MethodSettings m = o.method;
  // The classical methods' range: --maxdisp, else the one default (the bundled weights' own).
  m.range = o.network.given(o.network.maxdisp_option)
                ? static_cast<double>(o.network.config.maxdisp)
                : kDefaultMaxdisp;
  m.max_memory_mb = o.predictor.max_memory_mb;
  return make_disparity_method(m, [&] { return make_network_method(o); });
}

void write_scored(const Prediction& p, const DisparityMethod& method, const RigGeometry* rig,
                  const RunOptions& run, const DisparityMap* gt, const std::string& gt_name) {
  if (gt) {
    check_same_size(p.sample.left, "the left image", gt->value, "the ground truth");
    DisparityMap scored = *gt;
    if (run.min_confidence > 0) scored.valid = ((gt->valid != 0) & (p.disparity > 0)) / 255;
    report_metrics(p.disparity, scored, method.maxdisp(), p.sample.id, gt_name);
  }
  write_outputs(p, method, rig, run, gt);
}

void read_geometry(const InferOptions& o, std::unique_ptr<RigGeometry>& rig,
                   std::unique_ptr<Rectifier>& rectifier) {
  if (!o.rig_path.empty() && !o.calib_path.empty()) {
    throw Error("infer: give --rig or --calib, not both (a calibration holds its rectified rig)");
  }
  if (!o.rig_path.empty()) rig = std::make_unique<RigGeometry>(read_rig(o.rig_path));
  if (!o.calib_path.empty()) {
    const TrinocularCalibration c = read_calibration(o.calib_path);
    rig = std::make_unique<RigGeometry>(c.rig());
    rectifier = std::make_unique<Rectifier>(c);
  }
  const OutputOptions& w = o.run.outputs;
  if (!w.pfm && !w.png && !w.color && !(rig && (w.depth || w.ply))) {
    throw Error(std::string("infer: every output is turned off (--no-pfm --no-png --no-color") +
                (rig ? " --no-depth --no-ply" : "; depth and points need --rig or --calib") +
                "): nothing would be written");
  }
}

namespace {

// A rig of K views (its rig.json's "views") runs one sample: --left and one --view per view.
void check_rig_views(const InferOptions& o, const RigGeometry* rig) {
  const bool rig_has_views = rig && !rig->views.empty();
  if (o.rig_views.empty()) {
    if (rig_has_views) {
      throw Error(
          fmt::format("infer: the rig {} names {} views beside Left: give their images "
                      "with --view, one for each in its order",
                      o.rig_path, rig->views.size()));
    }
    return;
  }
  if (!rig_has_views) {
    throw Error(
        "infer: --view needs a --rig whose \"views\" place each view (e.g. [{\"x\": 0.16}, "
        "{\"y\": -0.08}]: its centre in metres on Left's row or column)");
  }
  if (!o.middle.empty() || !o.top.empty() || !o.right.empty()) {
    throw Error("infer: --view gives every view beside Left: not with --middle, --top or --right");
  }
  if (!o.list.empty() || !o.frames.empty() || !o.video.empty() || !o.bag.empty() ||
      o.stdin_requests) {
    throw Error("infer: --view runs one sample: give --left and the --view images");
  }
}

}  // namespace

void check_layout(const InferOptions& o, const RigGeometry* rig) {
  const bool l_shaped_rig = rig && rig->layout == RigLayout::kLShaped;
  check_rig_views(o, rig);
  if (o.top.empty()) return;  // a stream's frames are checked one by one (check_sample_layout)
  if (!o.middle.empty()) {
    throw Error("infer: --top is an L-shaped rig's view, --middle an in-line rig's: give one");
  }
  if (rig && !l_shaped_rig) {
    throw Error("infer: --top needs an L-shaped rig, but " + rig_file(o) +
                " is in line (give \"layout\": \"l-shaped\" and \"baseline_lt\")");
  }
  if (o.left.empty() || o.right.empty() || !o.list.empty() || !o.frames.empty() ||
      !o.video.empty() || !o.bag.empty() || o.stdin_requests) {
    throw Error("infer: --top runs one sample: give --left, --top and --right");
  }
}

void check_ratio(const InferOptions& o, const RigGeometry* rig) {
  const std::string& geometry = rig_file(o);
  if (rig) {
    o.network.check_ratio_matches(rig->ratio(),
                                  geometry.empty() ? "the bag's camera_info" : geometry);
  }
}

void check_method_options(const InferOptions& o) {
  if (!method_info(o.method.method).classical) return;
  if (o.hints_given && o.hints != "none") {
    throw Error("infer: --hints guides the network; --method " +
                std::string(method_name(o.method.method)) + " takes none");
  }
  if (!o.network.weights.empty() || !o.network.pair_weights.empty()) {
    throw Error(
        "infer: --weights and --pair-weights are the network's: add --method net (the "
        "default method is " +
        std::string(method_name(kDefaultMethod)) + ")");
  }
}

void run_one_sample(const InferOptions& o, DisparityMethod& method, const RigGeometry* rig,
                    const Rectifier* rectifier, bool hint_file) {
  if (o.run.seed_range) throw Error("infer: --seed-range is for a stream's frames, not one sample");
  if (!o.run.json.empty()) {
    throw Error(
        "infer: --json reports a stream's frame rate: give it with --list, --frames, "
        "--video, --bag or --stdin, not one sample");
  }
  if (o.left.empty() || (o.right.empty() && o.rig_views.empty())) {
    throw Error(
        "infer: give --left and --right (and --middle for a triple), or --list and --root, or "
        "--frames, --video or --bag");
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string id = fs::path(o.left).stem().string();
  Sample s = !o.rig_views.empty() ? read_rig_views(id, o.left, o.rig_views, *rig)
             : o.top.empty()      ? read_views(id, o.left, o.middle, o.right)
                                  : read_l_shaped_views(id, o.left, o.top, o.right);
  std::unique_ptr<DisparityMap> gt;
  if (!o.gt.empty()) {
    gt = std::make_unique<DisparityMap>(
        o.gt_scale > 0 ? read_disparity(o.gt, DisparityEncoding::kScaled, o.gt_scale)
                       : read_disparity(o.gt));
  }
  s = rectified(rectifier, std::move(s));
  // Hints lie on the Left view the network sees: the rectified one where --calib is given.
  if (hint_file) s.hints = read_hints(o.hints, s.size());
  if (o.run.verbose) spdlog::info("read inputs in {:.3f} s", seconds_since(t0));
  const RunOptions run = run_options(o);
  write_scored(predict_sample(method, s, run.out, rig, run), method, rig, run, gt.get(), o.gt);
  spdlog::info("wrote {} ({}{})", o.run.out, s.binocular ? "binocular deployment, " : "",
               rig ? "disparity, depth, point cloud" : "disparity only: no --rig");
}

std::unique_ptr<Dataset> open_stream(const InferOptions& o, RigLayout layout) {
  if (!o.frames.empty()) return make_frames_dataset(o.frames);
  if (o.video.empty()) {
    DatasetOptions d;
    d.kind = o.dataset;
    d.root = o.root;
    d.list = o.list;
    return make_dataset(d);
  }
#ifdef TRISTEREO_CLASSICAL_FRONT  // --video is handed over before (needs_full_tool)
  hand_over_to_full_tool("--video");
#else
  std::vector<int64_t> counts;
  std::unique_ptr<Dataset> videos = make_video_dataset(o.video, layout, &counts);
  for (size_t v = 0; v < counts.size(); ++v) {
    if (counts[v] != static_cast<int64_t>(videos->size())) {
      spdlog::warn("{} holds {} frames, the shortest video {}: its last {} are not run", o.video[v],
                   counts[v], videos->size(), counts[v] - static_cast<int64_t>(videos->size()));
    }
  }
  return videos;
#endif
}

}  // namespace tristereo::app
