// `tristereo infer`: its options and which run they ask for (run/: one sample, a stream, the
// --stdin server; ros/bag_run.h: a bag). Compiled twice: into the full tool, and with
// TRISTEREO_CLASSICAL_FRONT into the classical front end (app/hand_over.h), without LibTorch.

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <optional>

#include "app/commands.h"
#include "app/hand_over.h"
#include "app/infer_options.h"
#include "core/error.h"
#include "core/output_target.h"
#include "data/shard.h"
#include "run/request_server.h"
#include "run/stream_run.h"
#ifdef TRISTEREO_WITH_ROS
#include "ros/bag_run.h"
#endif

namespace tristereo::app {

namespace {

// The stream's part (--shard K/N), the whole stream without one.
Shard stream_shard(const InferOptions& o) {
  return o.shard.empty() ? Shard{} : parse_shard(o.shard);
}

// A recorded ROS drive (ros/bag_run.h), the rig from --rig, --calib or the bag's camera_info.
void run_bag(const InferOptions& o, std::unique_ptr<RigGeometry> rig, const Rectifier* rectifier) {
#ifdef TRISTEREO_WITH_ROS
  if (!o.list.empty() || !o.frames.empty() || !o.video.empty() || !o.left.empty()) {
    throw Error("infer: give --bag alone, not with --list, --frames, --video or --left");
  }
  const ros_bridge::BagRunOptions bag{o.bag,
                                      o.topics,
                                      o.slop,
                                      stream_shard(o),
                                      !o.rig_path.empty(),
                                      rig ? std::optional(rig->layout) : std::nullopt};
  ros_bridge::run_bag(bag, run_options(o), std::move(rig), rectifier,
                      [&](const RigGeometry* bag_rig) {
                        check_ratio(o, bag_rig);
                        return make_method(o);
                      });
#else
  throw Error(
      "infer --bag: this tristereo was built without ROS 1 (scripts/setup.sh installs "
      "it; then rebuild)");
#endif
}

// --list, --frames or --video: one stream into --out/<frame>.
void run_dataset_stream(const InferOptions& o, DisparityMethod& method, const RigGeometry* rig,
                        const Rectifier* rectifier) {
  const std::unique_ptr<Dataset> data = open_stream(o, rig ? rig->layout : RigLayout::kInline);
  const DatasetPart part = shard_of(*data, stream_shard(o));
  const RunOptions run = run_options(o);
  report_stream(run_stream(method, dataset_source(part), static_cast<int64_t>(part.size()),
                           rectifier, rig, run),
                method, run);
}

void run_infer(const InferOptions& o) {
#ifdef TRISTEREO_CLASSICAL_FRONT
  if (const std::string why = needs_full_tool(o); !why.empty()) hand_over_to_full_tool(why);
#endif
  std::unique_ptr<RigGeometry> rig;
  std::unique_ptr<Rectifier> rectifier;
  read_geometry(o, rig, rectifier);
  check_layout(o, rig.get());
  if (!o.run.json.empty()) output_target(o.run.json);  // refused now, not after the stream
  stream_shard(o);                                     // a bad --shard named before any work
  if (!o.bag.empty()) return run_bag(o, std::move(rig), rectifier.get());
  check_ratio(o, rig.get());
  const std::unique_ptr<DisparityMethod> method = make_method(o);
  check_method_options(o);
  const bool hint_file =
      !method_info(o.method.method).classical && hint_source(o.hints) == HintSource::kSample;
  const int streams = static_cast<int>(!o.list.empty()) + static_cast<int>(!o.frames.empty()) +
                      static_cast<int>(!o.video.empty()) + static_cast<int>(o.stdin_requests);
  if (streams > 1) throw Error("infer: give one of --list, --frames, --video and --stdin");
  // A stream's folder checked before its first frame (a server's before its first request).
  if (streams > 0) make_output_folder(o.run.out);
  if (streams > 0 && hint_file) throw Error("infer: --hints FILE is for one sample, not a stream");
  if (streams > 0 && !o.stdin_requests) {
    return run_dataset_stream(o, *method, rig.get(), rectifier.get());
  }
  if (!o.shard.empty()) {
    throw Error("infer: --shard splits a stream (--list, --frames, --video, --bag), not " +
                std::string(o.stdin_requests ? "--stdin's requests" : "one sample"));
  }
  if (o.stdin_requests) {
    return serve_requests(*method, std::cin, std::cout, rectifier.get(), rig.get(), run_options(o));
  }
  run_one_sample(o, *method, rig.get(), rectifier.get(), hint_file);
}

// The log on standard error from here on, its level kept (standard output carries replies).
void log_to_stderr() {
  const std::shared_ptr<spdlog::logger> log = spdlog::default_logger();
  log->sinks().clear();
  log->sinks().push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  log->set_pattern(kLogPattern);
}

void add_output_flags(CLI::App* cmd, InferOptions& o) {
  cmd->add_flag("!--no-pfm", o.run.outputs.pfm, "do not write disparity.pfm");
  cmd->add_flag("!--no-png", o.run.outputs.png, "do not write disparity.png (KITTI uint16 x256)");
  cmd->add_flag("!--no-color", o.run.outputs.color, "do not write disparity_color.png");
  cmd->add_flag("!--no-depth", o.run.outputs.depth, "do not write depth.pfm");
  cmd->add_flag("!--no-ply", o.run.outputs.ply, "do not write points.ply");
  cmd->add_option("--max-depth", o.run.outputs.max_depth, "metres; farther points are left out")
      ->capture_default_str()
      ->check(above(0));
  cmd->add_option("--color-max", o.run.outputs.color_max,
                  "disparity at the top of the colour map (default: maxdisp)")
      ->check(above(0));
  add_precision_option(*cmd, o.precision, "")->capture_default_str();
}

// What infer reads: one sample's views, a list, a rig's frames, videos or bag, or requests on
// standard input.
void add_infer_inputs(CLI::App& cmd, InferOptions& o) {
  cmd.add_option("--left", o.left, "Left (reference) image");
  cmd.add_option("--middle", o.middle, "Middle image (leave out for a stereo pair)");
  cmd.add_option("--right", o.right, "Right image");
  cmd.add_option("--view", o.rig_views,
                 "an image of a rig of K views (repeat it, in the order of its rig.json's "
                 "\"views\"; with --left and --rig, instead of --middle/--top/--right): tri-sgm "
                 "matches every view on its axis");
  cmd.add_option("--top", o.top,
                 "Top image of an L-shaped rig (above Left; in place of --middle): give a --rig "
                 "with \"layout\": \"l-shaped\" (or --ratio b_LR / b_LT); its pair is matched "
                 "along columns");
  cmd.add_option("--list", o.list, "list file of samples (paths relative to --root)");
  cmd.add_option("--frames", o.frames,
                 "a rig's recorded frames: DIR/left, DIR/middle and DIR/right with one image per "
                 "frame under the same name (no middle/: stereo pairs; top/ in its place: an "
                 "L-shaped rig), run as one stream (the "
                 "weights loaded once; reading, computing and writing overlapped) into "
                 "--out/<name>; prints the frame rate");
  cmd.add_option("--video", o.video,
                 "a rig's recorded videos, Left Middle Right (Left Top Right where --rig or "
                 "--calib is L-shaped; two: a stereo pair; any format OpenCV decodes), frame k "
                 "of each a sample, run as one stream into --out/frame_<k>")
      ->expected(2, 3);
  cmd.add_option("--bag", o.bag,
                 "a recorded ROS 1 drive: the --topics' images matched by stamp (within "
                 "--slop), run as one stream into --out/<stamp>/, or into a bag of the node's "
                 "messages where --out ends in .bag; the rig from --rig, --calib or the bag's "
                 "camera_info")
      ->check(CLI::ExistingFile);
  cmd.add_option("--topics", o.topics,
                 "with --bag: the Left, Middle and Right image topics (Left, Top, Right where "
                 "--rig or --calib is L-shaped, or the second topic's camera_info has a vertical "
                 "baseline, P[7]; two: a stereo pair)")
      ->expected(2, 3);
  cmd.add_option("--slop", o.slop,
                 "with --bag: the largest spread of stamps (s) fused into one set")
      ->capture_default_str()
      ->check(between(0.0, 3600.0));
  cmd.add_flag("--stdin", o.stdin_requests,
               "serve frames requested on standard input until it ends, one a line: LEFT "
               "[MIDDLE] RIGHT image paths (tab-separated where a path holds a space) or a JSON "
               "object {\"left\", \"middle\" or \"top\" (an L-shaped rig), \"right\", \"id\"}; "
               "each answered, once its "
               "files are written under --out/<id> (default: the frame's index), by a JSON line "
               "on standard output (\"files\", or \"error\" and the rest served); the log goes "
               "to standard error");
  cmd.add_option("--json", o.run.json,
                 "with a stream (--list, --frames, --video, --bag, --stdin): write the frames, "
                 "seconds, frames per second and peak memory to this JSON file");
  cmd.add_option("--shard", o.shard,
                 "K/N: run only the K-th of N parts of a stream (--list, --frames, --video, "
                 "--bag), a contiguous block of its frames, so that N processes (a Slurm job "
                 "array, N containers) each run one into its own --out");
  cmd.add_option("--root", o.root, "data root of --list");
  cmd.add_option("--dataset", o.dataset, "layout of --list lines: carla, kitti, eisats")
      ->capture_default_str();
}

// The rig: a description (ratio, depth, points) or a calibration that rectifies raw views.
void add_infer_rig(CLI::App& cmd, InferOptions& o) {
  cmd.add_option("--rig", o.rig_path,
                 "rig description JSON (focal_px, cx, cy, baseline_lm, baseline_lr): gives the "
                 "ratio, depth.pfm and points.ply");
  cmd.add_option("--calib", o.calib_path,
                 "calibration from tristereo calibrate: raw views are rectified on the fly, "
                 "the outputs are in the rectified Left view, depth and points in metres")
      ->check(CLI::ExistingFile);
}

// Which method, and the classical ones' settings.
void add_infer_method(CLI::App& cmd, InferOptions& o) {
  add_method_option(cmd, o.method.method,
                    "tri-sgm (multi-baseline semi-global matching of all three views on a learned "
                    "cost, writes confidence.pfm; the default, which won under cross-validation), "
                    "net (TriStereoNet checked by tri-sgm) or sgbm (OpenCV StereoSGBM on one "
                    "pair); the classical ones search [0, --maxdisp) on the wide scale");
  add_method_options(cmd, o.method, /*per_run=*/true);
  add_seed_range_flag(cmd, o.run.seed_range);
}

}  // namespace

void add_infer_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<InferOptions>();
  CLI::App* cmd = app.add_subcommand(
      "infer",
      "disparity (and with --rig depth and a point cloud) for a triple, a stereo pair "
      "(binocular deployment) or a list of samples");
  add_infer_inputs(*cmd, *o);
  add_infer_rig(*cmd, *o);
  cmd->add_option("--out", o->run.out, "output folder")->required();
  add_infer_method(*cmd, *o);
  add_min_confidence_option(
      *cmd, o->run.min_confidence,
      "write pixels less confident than this (confidence.pfm, in [0, 1]) as "
      "0 = unknown: in disparity.png (KITTI convention), black in the colour "
      "map, left out of depth.pfm and points.ply; metrics then cover the kept "
      "pixels");
  add_predictor_options(*cmd, o->predictor, o->hints,
                        ", or a disparity file on the Left view (PFM, or 16-bit PNG x256; 0 = no "
                        "hint), as a LiDAR projected into it");
  cmd->add_option("--gt", o->gt, "ground-truth disparity (wide scale): metrics and error.png");
  cmd->add_option("--gt-scale", o->gt_scale, "divisor of an 8-bit ground truth (Middlebury)")
      ->check(above(0));
  o->network.add_to(*cmd, /*weights_required=*/false);
  o->network.add_pair_weights_to(*cmd);
  add_output_flags(cmd, *o);
  cmd->callback([o, cmd, &run, &app] {
    o->run.verbose = app.get_option("--verbose")->as<bool>();
    o->hints_given = cmd->count("--hints") > 0;
    run = [o] {
      if (o->stdin_requests) log_to_stderr();  // before the first line: the weights' loading
      run_infer(*o);
    };
  });
}

}  // namespace tristereo::app
