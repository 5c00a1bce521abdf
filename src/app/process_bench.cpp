#include "app/process_bench.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/clock.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/process.h"
#include "data/image_io.h"
#include "infer/bundled_data.h"

namespace tristereo::app {

namespace fs = std::filesystem;

namespace {

using Views = std::map<std::string, std::string>;  // left / middle / right -> image path

struct Input {
  std::string name;
  Views views;
};

// The bundled KITTI pair as it is, and Art's view1/3/5 resized to 640x480 into `dir`.
std::vector<Input> inputs(const std::string& dir) {
  const std::string samples = data_root() + "/data/samples";
  const std::string kitti = samples + "/kitti2015/training";
  Input pair{
      "KITTI pair 1242x375",
      {{"left", kitti + "/image_2/000000_10.png"}, {"right", kitti + "/image_3/000000_10.png"}}};
  Input triple{"triple 640x480", {}};
  for (const auto& [view, name] : std::vector<std::pair<std::string, std::string>>{
           {"left", "view1"}, {"middle", "view3"}, {"right", "view5"}}) {
    const std::string from = samples + "/middlebury2005/Art/" + name + ".png";
    const cv::Mat image = read_image_as_stored(from);
    cv::Mat resized;
    cv::resize(image, resized, cv::Size(640, 480), 0, 0, cv::INTER_CUBIC);
    const std::string to = dir + "/art640_" + view + ".png";
    write_image_as_stored(to, resized);
    triple.views[view] = to;
  }
  return {pair, triple};
}

// DIR/<view>/0000.png ... : `count` copies of each view, for `infer --frames`.
std::string frames_dir(const std::string& dir, const Input& input, int count) {
  const std::string out = dir + "/frames_" + std::to_string(input.views.size());
  for (const auto& [view, path] : input.views) {
    fs::create_directories(out + "/" + view);
    for (int i = 0; i < count; ++i) {
      fs::copy_file(path, fmt::format("{}/{}/{:04d}.png", out, view, i),
                    fs::copy_options::overwrite_existing);
    }
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

std::string joined(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

// Wall seconds of `argv` as a process; throws Error with its log where it fails.
double timed_process(const std::vector<std::string>& argv, const std::string& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const int status = run_process(argv, {log, ""});
  const double seconds = seconds_since(t0);
  if (status != 0) {
    const std::vector<uint8_t> text = read_file_bytes(log);
    throw Error(fmt::format("bench --processes: exit status {} of {}\n{}", status, joined(argv),
                            std::string(text.begin(), text.end())));
  }
  return seconds;
}

// The median seconds from writing a request to `infer --stdin` to reading its reply, over the
// requests after the first.
double request_round_trip(const std::vector<std::string>& argv, const Views& views, int count) {
  ChildProcess server(argv);
  std::vector<double> trips;
  for (int i = 0; i <= count; ++i) {
    nlohmann::json request(views);
    request["id"] = fmt::format("{:04d}", i);
    const auto t0 = std::chrono::steady_clock::now();
    server.write_line(request.dump());
    const std::optional<std::string> line = server.read_line();
    const double seconds = seconds_since(t0);
    const nlohmann::json reply = nlohmann::json::parse(line.value_or("{}"), nullptr, false);
    if (!reply.is_object() || !reply.contains("files")) {
      throw Error(fmt::format("bench --processes: request {} to {} answered {}", i, joined(argv),
                              line.value_or("nothing")));
    }
    if (i > 0) trips.push_back(seconds);
  }
  if (server.wait() != 0) throw Error("bench --processes: " + joined(argv) + " failed at its end");
  return median(trips);
}

}  // namespace

nlohmann::ordered_json bench_processes(const ProcessBenchOptions& o) {
  if (o.runs < 1 || o.frames < 1)
    throw Error("bench --processes: --runs and --frames must be >= 1");
  const ScratchDir scratch("tristereo_bench_");
  // The `tristereo` a user runs (the front end beside the full tool), else this executable.
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const fs::path front = exe.parent_path() / "tristereo";
  const std::string self = fs::exists(front) ? front.string() : exe.string();
  const std::string log = scratch.path + "/process.log";
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  std::cout << "| input | method | one image, whole process (s) | stream: compute per frame (s) "
               "| ratio | stream frames/s | peak memory (MB) | request round trip (s) |\n"
               "|---|---|---|---|---|---|---|---|\n";
  for (const Input& input : inputs(scratch.path)) {
    const std::string frames = frames_dir(scratch.path, input, o.frames);
    for (const std::string& method : o.methods) {
      const std::vector<std::string> base = {
          self,   "--threads", std::to_string(o.threads), "infer", "--method",
          method, "--maxdisp", std::to_string(o.maxdisp)};
      std::vector<std::string> single = base;
      for (const auto& [view, path] : input.views) {
        single.push_back("--" + view);
        single.push_back(path);
      }
      single.insert(single.end(), {"--out", scratch.path + "/one"});
      std::vector<double> walls;
      for (int i = 0; i < o.runs; ++i) walls.push_back(timed_process(single, log));
      const double wall = median(walls);

      const std::string stats_path = scratch.path + "/stream.json";
      std::vector<std::string> stream = base;
      stream.insert(stream.end(),
                    {"--frames", frames, "--out", scratch.path + "/stream", "--json", stats_path});
      timed_process(stream, log);
      const std::vector<uint8_t> bytes = read_file_bytes(stats_path);
      const nlohmann::json stats = nlohmann::json::parse(bytes.begin(), bytes.end());
      const double warm = stats.at("compute_seconds_per_frame").get<double>();
      const double fps = stats.at("frames_per_second").get<double>();
      const double peak = stats.at("peak_memory_mb").get<double>();

      std::vector<std::string> serve = base;
      serve.insert(serve.end(), {"--stdin", "--out", scratch.path + "/served"});
      const double trip = request_round_trip(serve, input.views, o.frames);

      std::cout << fmt::format(
                       "| {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.0f} | {:.2f} |\n",
                       input.name, method, wall, warm, warm > 0 ? wall / warm : 0.0, fps, peak,
                       trip)
                << std::flush;
      out.push_back({{"input", input.name},
                     {"method", method},
                     {"single_image_s", wall},
                     {"stream_compute_s_per_frame", warm},
                     {"stream_frames_per_second", fps},
                     {"stream_frames", stats.at("frames")},
                     {"stream_peak_memory_mb", peak},
                     {"request_round_trip_s", trip},
                     {"threads", o.threads},
                     {"maxdisp", o.maxdisp}});
    }
  }
  return out;
}

}  // namespace tristereo::app
