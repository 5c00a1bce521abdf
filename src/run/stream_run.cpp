#include "run/stream_run.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/clock.h"
#include "core/file_util.h"
#include "core/pipeline.h"
#include "core/progress.h"
#include "infer/memory_estimate.h"

namespace fs = std::filesystem;

namespace tristereo {

FrameSource dataset_source(const Dataset& data) {
  auto next = std::make_shared<size_t>(0);
  return [&data, next]() -> std::optional<StreamFrame> {
    if (*next >= data.size()) return std::nullopt;
    return StreamFrame{data.get((*next)++), 0, ""};
  };
}

StreamStats run_stream(DisparityMethod& method, const FrameSource& source, int64_t total,
                       const Rectifier* rectifier, const RigGeometry* rig,
                       const RunOptions& options,
                       const std::function<void(const Prediction&)>& write, bool keep_going) {
  std::optional<ProgressBar> bar;
  if (total >= 0) bar.emplace("infer", total, "frames");
  StreamStats stats;
  std::optional<StreamRangeSeed> seed;
  if (options.seed_range) seed.emplace();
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
      const std::string dir = (fs::path(options.out) / f.sample.id).string();
      into_error(keep_going, p.error, [&] {
        p = predict_sample(method, std::move(f.sample), dir, rig, options, seed ? &*seed : nullptr);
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
      write_outputs(p, method, rig, options);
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

void report_stream(const StreamStats& st, const DisparityMethod& method,
                   const RunOptions& options) {
  const double fps = st.seconds > 0 ? static_cast<double>(st.frames) / st.seconds : 0;
  const double per_frame = st.frames > 0 ? st.compute_seconds / static_cast<double>(st.frames) : 0;
  spdlog::info(
      "{} frames in {:.2f} s: {:.2f} frames/s ({} {:.3f} s a frame), peak memory {:.0f} MB; "
      "results under {}",
      st.frames, st.seconds, fps, method.label(), per_frame, st.peak_memory_mb, options.out);
  if (options.json.empty()) return;
  nlohmann::ordered_json j = {{"method", method.label()},
                              {"frames", st.frames},
                              {"failed", st.failed},
                              {"seconds", st.seconds},
                              {"frames_per_second", fps},
                              {"compute_seconds_per_frame", per_frame},
                              {"peak_memory_mb", st.peak_memory_mb}};
  write_file_atomically(options.json, j.dump(2) + "\n");
}

}  // namespace tristereo
