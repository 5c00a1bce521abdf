// `tristereo infer` and `tristereo demo`; compiled twice: into the full tool, and with
// TRISTEREO_CLASSICAL_FRONT into the classical front end (app/hand_over.h), without LibTorch.

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <functional>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "app/commands.h"
#include "app/hand_over.h"
#include "calib/calibration.h"
#include "classical/sgbm.h"
#include "classical/tri_sgm.h"
#include "core/clock.h"
#include "core/disparity_range.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/output_target.h"
#include "core/pipeline.h"
#include "core/progress.h"
#include "core/rig.h"
#include "data/datasets.h"
#include "data/frame_requests.h"
#include "data/image_io.h"
#include "data/pfm.h"
#include "data/shard.h"
#include "infer/color_map.h"
#include "infer/cost_network_file.h"
#include "infer/disparity_method.h"
#include "infer/memory_estimate.h"
#include "infer/outputs.h"
#include "infer/predictor_settings.h"
#ifndef TRISTEREO_CLASSICAL_FRONT  // the full tool's: the network, the metrics, videos
#include "data/batch.h"
#include "data/video_frames.h"
#include "infer/network_method.h"
#include "infer/predictor.h"
#include "metrics/disparity_metrics.h"
#include "model/precision.h"
#endif
#ifdef TRISTEREO_WITH_ROS
#include "ros/bag_frames.h"
#include "ros/ros_messages.h"
#endif

namespace fs = std::filesystem;

namespace tristereo::app {

namespace {

struct InferOptions {
  NetworkOptions network;
  std::string method = kDefaultMethod, sgbm_pair = "narrow", views = "both";
  bool fill = true;  // tri-sgm's holes filled: a dense map, as the network's
  TriSgmOptions tri_sgm = front_end_tri_sgm_options();  // --method tri-sgm's tunable settings
  std::string left, middle, right;
  std::string top;                     // an L-shaped rig's Top view, in Middle's place
  std::vector<std::string> rig_views;  // --view: a rig of K views' images, in the rig's order
  std::string list, root, dataset = "carla";
  std::string frames;              // a rig's recorded frames: frames/left, [middle,] right
  std::vector<std::string> video;  // or its videos: Left, [Middle,] Right
  std::string bag;  // a recorded ROS drive, its image `topics` matched by stamp within `slop`
  std::vector<std::string> topics;
  double slop = 0.01;
  bool stdin_requests = false;  // frames requested on standard input, answered on its output
  bool seed_range = false;      // a stream's classical ranges from the previous frame
  std::string shard;            // --shard K/N: a stream's K-th of N parts (data/shard.h)
  std::string json;             // a stream's frame rate and memory
  std::string rig_path, calib_path, out, precision = "auto";
  std::string gt;
  double gt_scale = 0;  // 0: by file type (PFM, KITTI PNG)
  OutputOptions outputs;
  bool verbose = false;
  double min_confidence = 0;          // pixels below it are written as 0 (unknown)
  PredictorSettings predictor;        // the network's (hint source from `hints`)
  std::string hints = kDefaultHints;  // tri-sgm | none | a file
  bool hints_given = false;           // on the command line (a classical method refuses them)
  VetoModelNames veto_models;         // none | bundled | a file, for triples and for pairs
};

#ifndef TRISTEREO_CLASSICAL_FRONT
// The network a run uses: --weights or the bundled ones, with the rig's baseline ratio.
std::unique_ptr<DisparityMethod> make_network_method(const InferOptions& o,
                                                     const RigGeometry* rig) {
  NetworkOptions options = o.network;
  if (options.weights.empty()) options.weights = bundled_weights_path();
  const Precision p = parse_precision(o.precision);
  spdlog::debug("precision {}{}", precision_name(p), o.precision == "auto" ? " (auto)" : "");
  // The weights do not depend on the ratio: each sample carries its rig's (predict_sample).
  auto predictor = std::make_shared<Predictor>(
      make_network(options), p, predictor_settings(o.predictor, o.hints, o.veto_models));
  add_deployment_networks(*predictor, o.network);
  return network_method(predictor);
}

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
// The classical front end has neither the network nor the metrics (LibTorch), nor ROS nor video
// decoding: it hands the command line to the full tool (app/hand_over.h), before any work where
// run_infer asks this.
std::string needs_full_tool(const InferOptions& o) {
  if (o.method == "net") return "--method net";
  if (!o.gt.empty()) return "--gt (the metrics)";
  if (!o.bag.empty()) return "--bag";
  // OpenCV's video decoding loads ffmpeg and GStreamer: a tenth of a second of every start-up.
  if (!o.video.empty()) return "--video";
  return "";
}

std::unique_ptr<DisparityMethod> make_network_method(const InferOptions&, const RigGeometry*) {
  hand_over_to_full_tool("--method net");
}

void report_metrics(const cv::Mat&, const DisparityMap&, double, const std::string&,
                    const std::string&) {
  hand_over_to_full_tool("--gt (the metrics)");
}
#endif

// The network a run uses (--weights or the bundled ones, with the rig's ratio), or the
// classical matcher --method names over [0, --maxdisp).
std::unique_ptr<DisparityMethod> make_method(const InferOptions& o, const RigGeometry* rig) {
  if (o.seed_range && o.method == "net") {
    throw Error("--seed-range is for the classical methods (sgbm, tri-sgm), not net");
  }
  MethodSettings m;
  m.method = o.method;
  // The classical methods' range: --maxdisp, else the one default (the bundled weights' own).
  m.range = o.network.given(o.network.maxdisp_option)
                ? static_cast<double>(o.network.config.maxdisp)
                : kDefaultMaxdisp;
  m.sgbm_pair = parse_sgbm_pair(o.sgbm_pair);
  m.tri_sgm = o.tri_sgm;
  m.tri_sgm.views = parse_tri_sgm_views(o.views);
  m.tri_sgm.fill = o.fill;
  m.max_memory_mb = o.predictor.max_memory_mb;
  return make_disparity_method(m, [&] { return make_network_method(o, rig); });
}

// One sample's prediction, before it is written.
struct Prediction {
  Sample sample;
  std::string dir;  // where its outputs go
  cv::Mat disparity, confidence;
  PredictTimes times;
  double seconds = 0;  // its computation's
  int64_t line = 0;    // of a request stream (--stdin): the request's line
  std::string error;   // of a request stream: why this frame has no outputs
};

// A sample's views are of the rig's layout: a Top view where the rig is L-shaped, none where
// it is in line (a stereo pair, the L-R pair of either, runs on both).
void check_sample_layout(const Sample& sample, const RigGeometry* rig, const InferOptions& o) {
  if (!rig || sample.binocular || (rig->layout == RigLayout::kLShaped) == sample.l_shaped()) {
    return;
  }
  const std::string& named = o.rig_path.empty() ? o.calib_path : o.rig_path;
  if (rig->layout == RigLayout::kLShaped) {
    throw Error("infer: the rig " + named + " is L-shaped, but " + sample.id +
                " has no Top view (give it with --top, a --frames folder with top/, or a "
                "--list whose root's rig.json is L-shaped)");
  }
  throw Error("infer: the rig " + named + " is in line, but " + sample.id +
              " is an L-shaped rig's (a Top view)");
}

// The method on `sample` at the rig's ratio (else --ratio's, else the method's own); a stream's
// `seed` (--seed-range) limits its search and takes its disparity.
Prediction predict_sample(DisparityMethod& method, Sample sample, std::string dir,
                          const RigGeometry* rig, const InferOptions& o,
                          StreamRangeSeed* seed = nullptr) {
  if (rig) {
    const std::string& named = o.rig_path.empty() ? o.calib_path : o.rig_path;
    rig->check_image(sample.left.cols, sample.left.rows, named.empty() ? "the rig" : named);
  }
  check_sample_layout(sample, rig, o);
  sample.rig_ratio = rig ? rig->ratio() : o.network.rig_ratio();
  if (seed) seed->limit(sample);
  Prediction p;
  p.disparity = method.predict(sample, &p.times, &p.confidence);
  if (seed) seed->remember(p.disparity);
  if (o.min_confidence > 0) {
    if (p.confidence.empty()) {
      throw Error("infer: --min-confidence needs a method with a confidence (net, tri-sgm)");
    }
    p.disparity.setTo(0, p.confidence < o.min_confidence);
  }
  p.sample = std::move(sample);
  p.dir = std::move(dir);
  return p;
}

// Its files (and with ground truth its metrics and error map), returned; the stage times with -v.
std::vector<std::string> write_outputs(const Prediction& p, const DisparityMethod& method,
                                       const RigGeometry* rig, const InferOptions& o,
                                       const DisparityMap* gt) {
  const auto w0 = std::chrono::steady_clock::now();
  OutputOptions outputs = o.outputs;
  if (outputs.color_max <= 0) outputs.color_max = method.maxdisp();
  const Sample& sample = p.sample;
  if (gt) {  // scored first: a ground truth with nothing to score is an error before any file
    check_same_size(sample.left, "the left image", gt->value, "the ground truth");
    DisparityMap scored = *gt;
    if (o.min_confidence > 0) scored.valid = ((gt->valid != 0) & (p.disparity > 0)) / 255;
    report_metrics(p.disparity, scored, method.maxdisp(), sample.id,
                   o.gt.empty() ? "the ground truth" : o.gt);
  }
  std::vector<std::string> written =
      write_prediction(p.dir, sample.left, p.disparity, rig, outputs, p.confidence);
  if (gt) {
    written.push_back((fs::path(p.dir) / "error.png").string());
    write_png(written.back(), error_map(p.disparity, *gt));
  }
  for (const std::string& f : remove_stale_outputs(p.dir, written)) {
    spdlog::debug("removed {}, an earlier run's output this run does not write", f);
  }
  if (o.verbose) {
    const PredictTimes& t = p.times;
    spdlog::info(
        "{}: {}x{}, prepare {:.3f} s, {} {:.3f} s (views upscaled {:.2f}x), refine {:.3f} s, "
        "write {:.3f} s; memory: {} peak {:.0f} MB so far",
        sample.id, sample.left.cols, sample.left.rows, t.prepare, method.label(), t.network,
        t.upscale, t.refine, seconds_since(w0),
        t.memory_estimate > 0
            ? fmt::format("estimated {:.0f} MB,", t.memory_estimate / (1024.0 * 1024.0))
            : std::string(),
        peak_resident_bytes() / (1024.0 * 1024.0));
  }
  return written;
}

void process(DisparityMethod& method, const Sample& sample, const std::string& dir,
             const RigGeometry* rig, const InferOptions& o, const DisparityMap* gt) {
  write_outputs(predict_sample(method, sample, dir, rig, o), method, rig, o, gt);
}

// The sample in the calibration's rectified frame, where the outputs are written.
Sample rectified(const Rectifier* rectifier, Sample s) {
  if (!rectifier) return s;
  s.left = rectifier->rectify(s.left, 0);
  s.right = rectifier->rectify(s.right, 2);
  if (s.l_shaped()) {
    s.top = rectifier->rectify(s.top, 1);  // an L-shaped calibration's view 1 (check_layout)
  } else {
    s.middle = s.binocular ? s.right : rectifier->rectify(s.middle, 1);
  }
  return s;
}

struct StreamStats {
  int64_t frames = 0, failed = 0;  // failed: requests answered with an error (--stdin)
  double seconds = 0, compute_seconds = 0, peak_memory_mb = 0;
};

// A frame as a stream's source gives it.
struct StreamFrame {
  Sample sample;      // its id set even where it could not be read
  int64_t line = 0;   // of a request stream: the request's line
  std::string error;  // of a request stream: why it could not be read (the stream goes on)
};
using FrameSource = std::function<std::optional<StreamFrame>()>;

FrameSource dataset_source(const Dataset& data) {
  auto next = std::make_shared<size_t>(0);
  return [&data, next]() -> std::optional<StreamFrame> {
    if (*next >= data.size()) return std::nullopt;
    return StreamFrame{data.get((*next)++), 0, ""};
  };
}

// Runs `f`; where a frame's errors stay with it (a request stream), the message of what it
// throws goes into `error` instead.
template <class F>
void into_error(bool keep_going, std::string& error, F&& f) {
  if (!keep_going) return f();
  try {
    f();
  } catch (const std::exception& e) {
    error = e.what();
  }
}

// A stream's frames through one process with the weights loaded once: the next frame is read
// (and rectified) while this one is computed and the previous one written (core/pipeline.h), so
// memory stays flat, and the outputs are those of the frames run one by one. `write` takes each
// prediction in the stream's order (write_outputs where not given). `total` frames drive a
// progress bar (none where unknown, < 0). With `keep_going` a frame that fails carries its error
// to `write` and the stream goes on; otherwise the first error ends it.
StreamStats run_stream(DisparityMethod& method, const FrameSource& source, int64_t total,
                       const Rectifier* rectifier, const RigGeometry* rig, const InferOptions& o,
                       const std::function<void(const Prediction&)>& write = {},
                       bool keep_going = false) {
  std::optional<ProgressBar> bar;
  if (total >= 0) bar.emplace("infer", total, "frames");
  StreamStats stats;
  std::optional<StreamRangeSeed> seed;
  if (o.seed_range) seed.emplace();
  PipelineStages<StreamFrame, Prediction> stages;
  stages.read = [&]() {
    std::optional<StreamFrame> f = source();
    if (f && f->error.empty()) {
      into_error(keep_going, f->error,
                 [&] { f->sample = rectified(rectifier, std::move(f->sample)); });
    }
    return f;
  };
  stages.compute = [&](StreamFrame f) {
    Prediction p;
    p.sample.id = f.sample.id;
    p.error = f.error;
    const auto c0 = std::chrono::steady_clock::now();
    if (p.error.empty()) {
      const std::string dir = (fs::path(o.out) / f.sample.id).string();
      into_error(keep_going, p.error, [&] {
        p = predict_sample(method, std::move(f.sample), dir, rig, o, seed ? &*seed : nullptr);
      });
    }
    p.seconds = seconds_since(c0);
    p.line = f.line;
    // Per served frame: a failed request's time is not a frame's.
    if (p.error.empty()) stats.compute_seconds += p.seconds;
    ++(p.error.empty() ? stats.frames : stats.failed);
    return p;
  };
  stages.write = [&](Prediction p) {
    if (write) {
      write(p);
    } else {
      write_outputs(p, method, rig, o, nullptr);
    }
    if (bar) bar->advance(1, p.sample.id);
  };
  const auto t0 = std::chrono::steady_clock::now();
  run_pipeline(stages);
  if (bar) bar->finish();
  stats.seconds = seconds_since(t0);
  stats.peak_memory_mb = peak_resident_bytes() / (1024.0 * 1024.0);
  return stats;
}

void report_stream(const StreamStats& st, const DisparityMethod& method, const InferOptions& o) {
  const double fps = st.seconds > 0 ? static_cast<double>(st.frames) / st.seconds : 0;
  const double per_frame = st.frames > 0 ? st.compute_seconds / static_cast<double>(st.frames) : 0;
  spdlog::info(
      "{} frames in {:.2f} s: {:.2f} frames/s ({} {:.3f} s a frame), peak memory {:.0f} MB; "
      "results under {}",
      st.frames, st.seconds, fps, method.label(), per_frame, st.peak_memory_mb, o.out);
  if (o.json.empty()) return;
  nlohmann::ordered_json j = {{"method", method.label()},
                              {"frames", st.frames},
                              {"failed", st.failed},
                              {"seconds", st.seconds},
                              {"frames_per_second", fps},
                              {"compute_seconds_per_frame", per_frame},
                              {"peak_memory_mb", st.peak_memory_mb}};
  write_file_atomically(o.json, j.dump(2) + "\n");
}

// The frames requested on `in` (data/frame_requests.h), each read as its line arrives; a line
// that cannot be parsed or read, is too long or repeats an id becomes a frame with its error.
FrameSource request_source(std::istream& in, const std::string& name) {
  auto line = std::make_shared<int64_t>(0), index = std::make_shared<int64_t>(0);
  auto ids = std::make_shared<RequestIds>();
  return [&in, name, line, index, ids]() -> std::optional<StreamFrame> {
    bool too_long = false;
    while (const std::optional<std::string> text =
               read_request_line(in, kMaxRequestBytes, &too_long)) {
      StreamFrame f;
      f.line = ++*line;
      f.sample.id = fmt::format("{:06d}", *index);
      try {
        if (too_long) {
          throw Error(
              fmt::format("{}:{}: a line of more than {} bytes", name, *line, kMaxRequestBytes));
        }
        const std::optional<FrameRequest> r = parse_frame_request(*text, name, *line, *index);
        if (!r) continue;
        f.sample.id = r->id;
        f.sample = read_views(r->id, r->left, r->middle, r->right);
        ids->claim(r->id, fmt::format("{}:{}", name, *line), *line);
      } catch (const std::exception& e) {
        f.error = e.what();
      }
      ++*index;
      return f;
    }
    return std::nullopt;
  };
}

// One JSON line on standard output a request, in their order, once its files are written:
// {"line", "id", "out", "files", "seconds"} or {"line", "id", "error"}.
void reply(const Prediction& p, const DisparityMethod& method, const RigGeometry* rig,
           const InferOptions& o) {
  nlohmann::ordered_json j = {{"line", p.line}, {"id", p.sample.id}};
  std::string error = p.error;
  if (error.empty()) {
    into_error(true, error, [&] {
      j["files"] = write_outputs(p, method, rig, o, nullptr);
      j["out"] = p.dir;
      j["seconds"] = p.seconds;
    });
  }
  if (!error.empty()) j = {{"line", p.line}, {"id", p.sample.id}, {"error", error}};
  // Bytes that are not UTF-8 (a path's, quoted in an error) replaced: a reply is always JSON.
  std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
            << std::endl;  // flushed: the requester waits for it
}

// The log on standard error from here on, its level kept (standard output carries replies).
void log_to_stderr() {
  const std::shared_ptr<spdlog::logger> log = spdlog::default_logger();
  log->sinks().clear();
  log->sinks().push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  log->set_pattern(kLogPattern);
}

// --stdin: a robot process's requests served until their end, the weights loaded once; standard
// output carries the replies alone (the log goes to standard error). A request that fails is
// answered with its error and the rest are served; the run then ends in an error counting them.
void run_requests(DisparityMethod& method, const Rectifier* rectifier, const RigGeometry* rig,
                  const InferOptions& o) {
  spdlog::info(
      "infer --stdin: {} serving requests, one frame a line (LEFT [MIDDLE] RIGHT or a "
      "JSON object); replies on standard output",
      method.label());
  const StreamStats stats = run_stream(
      method, request_source(std::cin, "stdin"), -1, rectifier, rig, o,
      [&](const Prediction& p) { reply(p, method, rig, o); }, true);
  report_stream(stats, method, o);
  if (stats.failed > 0) {
    throw Error(fmt::format("infer --stdin: {} of {} requests failed (their replies say why)",
                            stats.failed, stats.failed + stats.frames));
  }
}

// The samples of --list, --frames or --video.
std::unique_ptr<Dataset> open_stream(const InferOptions& o) {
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
  std::unique_ptr<Dataset> videos = make_video_dataset(o.video, &counts);
  for (size_t v = 0; v < counts.size(); ++v) {
    if (counts[v] != static_cast<int64_t>(videos->size())) {
      spdlog::warn("{} holds {} frames, the shortest video {}: its last {} are not run", o.video[v],
                   counts[v], videos->size(), counts[v] - static_cast<int64_t>(videos->size()));
    }
  }
  return videos;
#endif
}

// The stream's part (--shard K/N), the whole stream without one.
Shard stream_shard(const InferOptions& o) {
  return o.shard.empty() ? Shard{} : parse_shard(o.shard);
}

// --ratio, where named, must be the rig's.
void check_ratio(const InferOptions& o, const RigGeometry* rig) {
  const std::string& geometry = o.rig_path.empty() ? o.calib_path : o.rig_path;
  if (rig) {
    o.network.check_ratio_matches(rig->ratio(),
                                  geometry.empty() ? "the bag's camera_info" : geometry);
  }
}

#ifdef TRISTEREO_WITH_ROS
bool writes_bag(const InferOptions& o) {
  return o.out.size() > 4 && o.out.compare(o.out.size() - 4, 4, ".bag") == 0;
}
#endif

#ifdef TRISTEREO_WITH_ROS
// The rectification of a bag's raw views (every topic image_raw) by their camera_info, where
// neither --calib nor --rig says how (with --rig the views are taken as rectified already).
std::unique_ptr<Rectifier> camera_info_rectification(const InferOptions& o,
                                                     const ros_bridge::BagFrames& frames,
                                                     const Rectifier* calibration) {
  const auto raw = std::count_if(o.topics.begin(), o.topics.end(), ros_bridge::is_raw_image_topic);
  if (raw == 0 || calibration || !o.rig_path.empty()) return nullptr;
  if (raw != static_cast<long>(o.topics.size())) {
    throw Error(o.bag +
                ": --topics mixes raw (image_raw) and rectified views: give the same kind "
                "for every camera");
  }
  if (!frames.rig()) {
    throw Error(o.bag + ": the raw views of " + o.topics.front() +
                " need their cameras' camera_info (D, K, R, P) beside them to be rectified, or "
                "--calib");
  }
  if (!frames.camera_info_has_intrinsics()) {  // K all zero: ROS's "uncalibrated"
    spdlog::warn(
        "{}: the camera_info beside {} gives no raw intrinsics (K is 0): its views are "
        "taken as rectified, the rig from its projections P",
        o.bag, o.topics.front());
    return nullptr;
  }
  spdlog::info("{}: raw views, rectified by their camera_info (D, K, R, P)", o.bag);
  return frames.camera_info_rectifier();
}
#endif

// A recorded ROS drive: its sets through the stream, the rig from --rig, --calib or the bag's
// camera_info; outputs into --out/<stamp>/, or for an --out ending in .bag the node's messages
// into a bag of their own, stamped as the views were.
void run_bag(const InferOptions& o, std::unique_ptr<RigGeometry> rig, const Rectifier* rectifier) {
#ifdef TRISTEREO_WITH_ROS
  if (!o.list.empty() || !o.frames.empty() || !o.video.empty() || !o.left.empty()) {
    throw Error("infer: give --bag alone, not with --list, --frames, --video or --left");
  }
  ros_bridge::BagFrames frames(o.bag, o.topics, o.slop, stream_shard(o));
  // Raw cameras' views (image_raw) are rectified by --calib, or else by their camera_info.
  const std::unique_ptr<Rectifier> by_info = camera_info_rectification(o, frames, rectifier);
  if (by_info) rectifier = by_info.get();
  if (!rig && frames.rig()) rig = std::make_unique<RigGeometry>(*frames.rig());
  check_ratio(o, rig.get());
  const std::unique_ptr<DisparityMethod> method = make_method(o, rig.get());
  // The bag is read once, in order: each set's Left header is kept from its reading (the
  // pipeline's reader) to its writing (its writer).
  std::mutex headers_mutex;
  std::deque<std_msgs::Header> headers;
  const bool into_bag = writes_bag(o);
  const FrameSource source = [&]() -> std::optional<StreamFrame> {
    std::optional<std::pair<Sample, std_msgs::Header>> set = frames.next();
    if (!set) return std::nullopt;
    if (into_bag) {
      const std::lock_guard<std::mutex> lock(headers_mutex);
      headers.push_back(set->second);
    }
    return StreamFrame{std::move(set->first), 0, ""};
  };
  std::unique_ptr<ros_bridge::BagWriter> out;
  std::function<void(const Prediction&)> write;
  if (into_bag) {
    if (!rig) {
      throw Error(o.out +
                  ": a bag's messages need the rig's geometry: the bag holds no "
                  "camera_info beside " +
                  o.topics.front() + "; give --rig or --calib");
    }
    out = std::make_unique<ros_bridge::BagWriter>(o.out, "/tristereo");
    write = [&](const Prediction& p) {
      std_msgs::Header header;
      {
        const std::lock_guard<std::mutex> lock(headers_mutex);
        header = headers.front();
        headers.pop_front();
      }
      out->write(header, p.disparity, p.confidence, p.sample.left, *rig, method->maxdisp(),
                 ros_bridge::disparity_resolution(o.method), o.outputs.max_depth);
    };
  }
  report_stream(run_stream(*method, source, frames.left_frames(), rectifier, rig.get(), o, write),
                *method, o);
  if (out) out->close();
  const std::vector<int64_t>& unmatched = frames.unmatched();
  for (size_t t = 0; t < unmatched.size(); ++t) {
    if (unmatched[t] > 0) {
      spdlog::warn("{}: {} image(s) of {} matched no set within {} s", o.bag, unmatched[t],
                   o.topics[t], o.slop);
    }
  }
#else
  throw Error(
      "infer --bag: this tristereo was built without ROS 1 (scripts/setup.sh installs "
      "it; then rebuild)");
#endif
}

// --rig or --calib (not both): the rig's geometry, and the calibration's rectifier; with every
// output turned off there is nothing to write, an error.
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
  const OutputOptions& w = o.outputs;
  if (!w.pfm && !w.png && !w.color && !(rig && (w.depth || w.ply))) {
    throw Error(std::string("infer: every output is turned off (--no-pfm --no-png --no-color") +
                (rig ? " --no-depth --no-ply" : "; depth and points need --rig or --calib") +
                "): nothing would be written");
  }
}

// One sample from --left, --middle, --right (with --gt and --hints FILE), rectified where a
// calibration is given, into --out.
void run_one_sample(const InferOptions& o, DisparityMethod& method, const RigGeometry* rig,
                    const Rectifier* rectifier, bool hint_file) {
  if (o.seed_range) throw Error("infer: --seed-range is for a stream's frames, not one sample");
  if (!o.json.empty()) {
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
  if (o.verbose) spdlog::info("read inputs in {:.3f} s", seconds_since(t0));
  process(method, s, o.out, rig, o, gt.get());
  spdlog::info("wrote {} ({}{})", o.out, s.binocular ? "binocular deployment, " : "",
               rig ? "disparity, depth, point cloud" : "disparity only: no --rig");
}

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

// --top's sample and the rig (or calibration) agree: one sample (--left, --top, --right).
void check_layout(const InferOptions& o, const RigGeometry* rig) {
  const bool l_shaped_rig = rig && rig->layout == RigLayout::kLShaped;
  check_rig_views(o, rig);
  if (o.top.empty()) return;  // a stream's frames are checked one by one (check_sample_layout)
  if (!o.middle.empty()) {
    throw Error("infer: --top is an L-shaped rig's view, --middle an in-line rig's: give one");
  }
  if (rig && !l_shaped_rig) {
    throw Error("infer: --top needs an L-shaped rig, but " +
                (o.rig_path.empty() ? o.calib_path : o.rig_path) +
                " is in line (give \"layout\": \"l-shaped\" and \"baseline_lt\")");
  }
  if (o.left.empty() || o.right.empty() || !o.list.empty() || !o.frames.empty() ||
      !o.video.empty() || !o.bag.empty() || o.stdin_requests) {
    throw Error("infer: --top runs one sample: give --left, --top and --right");
  }
}

void run_infer(const InferOptions& o) {
#ifdef TRISTEREO_CLASSICAL_FRONT
  if (const std::string why = needs_full_tool(o); !why.empty()) hand_over_to_full_tool(why);
#endif
  std::unique_ptr<RigGeometry> rig;
  std::unique_ptr<Rectifier> rectifier;
  read_geometry(o, rig, rectifier);
  check_layout(o, rig.get());
  if (!o.json.empty()) output_target(o.json);  // refused now, not after the stream
  stream_shard(o);                             // a bad --shard named before any work
  if (!o.bag.empty()) {
    run_bag(o, std::move(rig), rectifier.get());
    return;
  }
  check_ratio(o, rig.get());
  const std::unique_ptr<DisparityMethod> method = make_method(o, rig.get());
  if (o.method != "net" && o.hints_given && o.hints != "none") {
    throw Error("infer: --hints guides the network; --method " + o.method + " takes none");
  }
  if (o.method != "net" && (!o.network.weights.empty() || !o.network.pair_weights.empty())) {
    throw Error(
        "infer: --weights and --pair-weights are the network's: add --method net (the "
        "default method is " +
        std::string(kDefaultMethod) + ")");
  }
  const bool hint_file = o.method == "net" && hint_source(o.hints) == HintSource::kSample;
  const int streams = static_cast<int>(!o.list.empty()) + static_cast<int>(!o.frames.empty()) +
                      static_cast<int>(!o.video.empty()) + static_cast<int>(o.stdin_requests);
  if (streams > 1) throw Error("infer: give one of --list, --frames, --video and --stdin");
  // A stream's folder checked before its first frame (a server's before its first request).
  if (streams > 0) make_output_folder(o.out);
  if (streams > 0 && !o.stdin_requests) {
    if (hint_file) throw Error("infer: --hints FILE is for one sample, not a stream");
    const std::unique_ptr<Dataset> data = open_stream(o);
    const DatasetPart part = shard_of(*data, stream_shard(o));
    report_stream(run_stream(*method, dataset_source(part), static_cast<int64_t>(part.size()),
                             rectifier.get(), rig.get(), o),
                  *method, o);
    return;
  }
  if (!o.shard.empty()) {
    throw Error("infer: --shard splits a stream (--list, --frames, --video, --bag), not " +
                std::string(o.stdin_requests ? "--stdin's requests" : "one sample"));
  }
  if (o.stdin_requests) {
    if (hint_file) throw Error("infer: --hints FILE is for one sample, not a stream");
    run_requests(*method, rectifier.get(), rig.get(), o);
    return;
  }
  run_one_sample(o, *method, rig.get(), rectifier.get(), hint_file);
}

void add_output_flags(CLI::App* cmd, InferOptions& o) {
  cmd->add_flag("!--no-pfm", o.outputs.pfm, "do not write disparity.pfm");
  cmd->add_flag("!--no-png", o.outputs.png, "do not write disparity.png (KITTI uint16 x256)");
  cmd->add_flag("!--no-color", o.outputs.color, "do not write disparity_color.png");
  cmd->add_flag("!--no-depth", o.outputs.depth, "do not write depth.pfm");
  cmd->add_flag("!--no-ply", o.outputs.ply, "do not write points.ply");
  cmd->add_option("--max-depth", o.outputs.max_depth, "metres; farther points are left out")
      ->capture_default_str()
      ->check(above(0));
  cmd->add_option("--color-max", o.outputs.color_max,
                  "disparity at the top of the colour map (default: maxdisp)")
      ->check(above(0));
  add_precision_option(*cmd, o.precision, "")->capture_default_str();
}

// ---- demo ----

struct DemoOptions {
  std::string out = "demo_output";
  std::string precision = "auto";
};

void run_demo(const DemoOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  InferOptions io;
  io.precision = o.precision;
  io.verbose = true;
  const std::string synth_dir = data_root() + "/data/demo/synthetic";
  const RigGeometry synth_rig = read_rig(synth_dir + "/rig.json");
  const std::unique_ptr<DisparityMethod> method = make_method(io, &synth_rig);
  spdlog::info("method {} (cost {}, maxdisp {}; learned cost {})", method->label(),
               tri_sgm_cost_name(io.tri_sgm.cost), method->maxdisp(), bundled_cost_network_path());

  Sample synth;
  synth.id = "synthetic";
  synth.left = read_image(synth_dir + "/left.png");
  synth.middle = read_image(synth_dir + "/middle.png");
  synth.right = read_image(synth_dir + "/right.png");
  const DisparityMap synth_gt = read_disparity(synth_dir + "/disparity.pfm");
  process(*method, synth, (fs::path(o.out) / "synthetic").string(), &synth_rig, io, &synth_gt);

  // Middlebury 2005 Art, half size: L view1, M view3, R view5, d_LR = disp1 / 2.
  const auto mb = make_middlebury_dataset(data_root() + "/data/samples/middlebury2005", "", 2.0);
  const Sample art = mb->get(0);
  process(*method, art, (fs::path(o.out) / "middlebury_art").string(), nullptr, io, &art.disparity);
  std::cout << fmt::format(
      "demo outputs in {}/synthetic (disparity, colour map, error map, depth, point cloud) and "
      "{}/middlebury_art; {:.1f} s in all\n",
      o.out, o.out, seconds_since(start));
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
                 "a rig's recorded videos, Left Middle Right (two: a stereo pair; any format "
                 "OpenCV decodes), frame k of each a sample, run as one stream into "
                 "--out/frame_<k>")
      ->expected(2, 3);
  cmd.add_option("--bag", o.bag,
                 "a recorded ROS 1 drive: the --topics' images matched by stamp (within "
                 "--slop), run as one stream into --out/<stamp>/, or into a bag of the node's "
                 "messages where --out ends in .bag; the rig from --rig, --calib or the bag's "
                 "camera_info")
      ->check(CLI::ExistingFile);
  cmd.add_option("--topics", o.topics,
                 "with --bag: the Left, Middle and Right image topics (two: a stereo pair)")
      ->expected(2, 3);
  cmd.add_option("--slop", o.slop,
                 "with --bag: the largest spread of stamps (s) fused into one set")
      ->capture_default_str()
      ->check(between(0.0, 3600.0));
  cmd.add_flag("--stdin", o.stdin_requests,
               "serve frames requested on standard input until it ends, one a line: LEFT "
               "[MIDDLE] RIGHT image paths (tab-separated where a path holds a space) or a JSON "
               "object {\"left\", \"middle\", \"right\", \"id\"}; each answered, once its "
               "files are written under --out/<id> (default: the frame's index), by a JSON line "
               "on standard output (\"files\", or \"error\" and the rest served); the log goes "
               "to standard error");
  cmd.add_option("--json", o.json,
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
  cmd.add_option("--method", o.method,
                 "tri-sgm (multi-baseline semi-global matching of all three views on a learned "
                 "cost, writes confidence.pfm; the default, which won under cross-validation), "
                 "net (TriStereoNet checked by tri-sgm) or sgbm (OpenCV StereoSGBM on one pair); "
                 "the classical ones search [0, --maxdisp) on the wide scale")
      ->capture_default_str();
  cmd.add_option("--views", o.views,
                 "with --method tri-sgm: both (trinocular), wide (L-R) or narrow (L-M) pair")
      ->capture_default_str();
  cmd.add_flag("--fill,!--no-fill", o.fill,
               "with --method tri-sgm: fill holes along rows by the background, the farther of "
               "their two neighbours (the default; --no-fill: 0 = unknown; confidence.pfm is 0 "
               "at the filled pixels either way)");
  cmd.add_option("--pair", o.sgbm_pair,
                 "with --method sgbm: narrow (L-M, times the ratio) or wide (L-R); a stereo "
                 "pair always uses its one pair")
      ->capture_default_str();
  add_tri_sgm_options(cmd, o.tri_sgm);
  add_seed_range_flag(cmd, o.seed_range);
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
  cmd->add_option("--out", o->out, "output folder")->required();
  add_infer_method(*cmd, *o);
  add_min_confidence_option(
      *cmd, o->min_confidence,
      "write pixels less confident than this (confidence.pfm, in [0, 1]) as "
      "0 = unknown: in disparity.png (KITTI convention), black in the colour "
      "map, left out of depth.pfm and points.ply; metrics then cover the kept "
      "pixels");
  add_predictor_options(*cmd, o->predictor, o->hints, o->veto_models,
                        ", or a disparity file on the Left view (PFM, or 16-bit PNG x256; 0 = no "
                        "hint), as a LiDAR projected into it");
  cmd->add_option("--gt", o->gt, "ground-truth disparity (wide scale): metrics and error.png");
  cmd->add_option("--gt-scale", o->gt_scale, "divisor of an 8-bit ground truth (Middlebury)")
      ->check(above(0));
  o->network.add_to(*cmd, /*weights_required=*/false);
  o->network.add_pair_weights_to(*cmd);
  add_output_flags(cmd, *o);
  cmd->callback([o, cmd, &run, &app] {
    o->verbose = app.get_option("--verbose")->as<bool>();
    o->hints_given = cmd->count("--hints") > 0;
    run = [o] {
      if (o->stdin_requests) log_to_stderr();  // before the first line: the weights' loading
      run_infer(*o);
    };
  });
}

void add_demo_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "the main job: the bundled weights on a bundled synthetic triple and a real Middlebury "
      "triple, with metrics against their ground truth");
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  add_precision_option(*cmd, o->precision, "")->capture_default_str();
  cmd->callback([o, &run] { run = [o] { run_demo(*o); }; });
}

}  // namespace tristereo::app
