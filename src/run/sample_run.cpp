#include "run/sample_run.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

#include "core/clock.h"
#include "core/error.h"
#include "data/image_io.h"
#include "infer/color_map.h"
#include "infer/memory_estimate.h"
#include "infer/outputs.h"
#include "run/frame_prediction.h"

namespace fs = std::filesystem;

namespace tristereo {

void check_sample_layout(const Sample& sample, const RigGeometry* rig,
                         const std::string& rig_name) {
  if (!rig || sample.binocular || (rig->layout == RigLayout::kLShaped) == sample.l_shaped()) {
    return;
  }
  if (rig->layout == RigLayout::kLShaped) {
    throw Error("infer: the rig " + rig_name + " is L-shaped, but " + sample.id +
                " has no Top view (give it with --top, a --frames folder with top/, a --list "
                "whose root's rig.json is L-shaped, or a --stdin request's \"top\")");
  }
  throw Error("infer: the rig " + rig_name + " is in line, but " + sample.id +
              " is an L-shaped rig's (a Top view)");
}

Prediction predict_sample(DisparityMethod& method, Sample sample, std::string dir,
                          const RigGeometry* rig, const RunOptions& options,
                          StreamRangeSeed* seed) {
  check_sample_layout(sample, rig, options.rig_name);
  FramePrediction f =
      predict_frame(method, sample, rig, options.rig_name.empty() ? "the rig" : options.rig_name,
                    options.ratio, options.min_confidence, seed);
  Prediction p;
  p.disparity = std::move(f.disparity);
  p.confidence = std::move(f.confidence);
  p.times = f.times;
  p.sample = std::move(sample);
  p.dir = std::move(dir);
  return p;
}

namespace {

void log_times(const Prediction& p, const DisparityMethod& method, double write_seconds) {
  const PredictTimes& t = p.times;
  spdlog::info(
      "{}: {}x{}, prepare {:.3f} s, {} {:.3f} s (views upscaled {:.2f}x), refine {:.3f} s, "
      "write {:.3f} s; memory: {} peak {:.0f} MB so far",
      p.sample.id, p.sample.left.cols, p.sample.left.rows, t.prepare, method.label(), t.network,
      t.upscale, t.refine, write_seconds,
      t.memory_estimate > 0
          ? fmt::format("estimated {:.0f} MB,", t.memory_estimate / (1024.0 * 1024.0))
          : std::string(),
      peak_resident_bytes() / (1024.0 * 1024.0));
}

}  // namespace

std::vector<std::string> write_outputs(const Prediction& p, const DisparityMethod& method,
                                       const RigGeometry* rig, const RunOptions& options,
                                       const DisparityMap* gt) {
  const auto w0 = std::chrono::steady_clock::now();
  OutputOptions outputs = options.outputs;
  if (outputs.color_max <= 0) outputs.color_max = method.maxdisp();
  std::vector<std::string> written =
      write_prediction(p.dir, p.sample.left, p.disparity, rig, outputs, p.confidence);
  if (gt) {
    written.push_back((fs::path(p.dir) / "error.png").string());
    write_png(written.back(), error_map(p.disparity, *gt));
  }
  for (const std::string& f : remove_stale_outputs(p.dir, written)) {
    spdlog::debug("removed {}, an earlier run's output this run does not write", f);
  }
  if (options.verbose) log_times(p, method, seconds_since(w0));
  return written;
}

Sample rectified(const Rectifier* rectifier, Sample s) {
  if (!rectifier) return s;
  s.left = rectifier->rectify(s.left, 0);
  s.right = rectifier->rectify(s.right, 2);
  if (s.l_shaped()) {
    s.top = rectifier->rectify(s.top, 1);  // an L-shaped calibration's view 1
  } else {
    s.middle = s.binocular ? s.right : rectifier->rectify(s.middle, 1);
  }
  return s;
}

}  // namespace tristereo
