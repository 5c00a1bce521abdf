// `tristereo bench`: forward and training-step times, per stage, against the Python research
// code run on the same machine in the same invocation.

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include <opencv2/imgproc.hpp>
#include "app/commands.h"
#include "app/process_bench.h"
#include "classical/sgbm.h"
#include "classical/tri_sgm.h"
#include "core/clock.h"
#include "core/disparity_range.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/process.h"
#include "core/threads.h"
#include "data/datasets.h"
#include "infer/bundled_data.h"
#include "infer/cost_network_file.h"
#include "infer/disparity_method.h"
#include "loss/losses.h"
#include "model/kernel_path.h"
#include "model/precision.h"
#include "model/stage_timer.h"
#include "model/tristereo_net.h"

namespace tristereo::app {

namespace {

struct BenchOptions {
  std::vector<std::string> sizes = {"256x512"};
  std::vector<std::string> train_sizes;
  int64_t maxdisp = 192;
  int64_t train_maxdisp = 96;
  int runs = 3;
  std::vector<std::string> precisions = {"fp32", "bf16"};
  std::string kernels = "fast";
  std::string batch_norm = "input";
  bool python = true;
  bool network = true;
  std::vector<std::string> matcher_sizes;  // classical matchers on a real triple, resized
  int matcher_maxdisp = kDefaultMaxdisp;
  std::vector<std::string> process_methods;  // --processes: whole processes of these methods
  int frames = 8;
  std::string json;
};

std::pair<int64_t, int64_t> parse_size(const std::string& s) {
  int h = 0, w = 0;
  if (std::sscanf(s.c_str(), "%dx%d", &h, &w) != 2 || h <= 0 || w <= 0) {
    throw Error("size '" + s + "': expected HEIGHTxWIDTH, e.g. 256x512");
  }
  return {h, w};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

// The Python reference, in its own process, on the same size; nullopt-like (empty) on failure.
nlohmann::json run_python(int64_t h, int64_t w, int64_t maxdisp, int runs, bool train) {
  std::vector<std::string> argv = {
      "/usr/bin/python3", data_root() + "/bench/python_reference_bench.py",
      "--height",         std::to_string(h),
      "--width",          std::to_string(w),
      "--maxdisp",        std::to_string(maxdisp),
      "--runs",           std::to_string(runs),
      "--threads",        std::to_string(at::get_num_threads())};
  if (train) argv.push_back("--train");
  std::string out;
  if (run_process_capture(argv, out) != 0 || out.empty()) return {};
  try {
    return nlohmann::json::parse(out);
  } catch (...) {
    return {};
  }
}

// Median seconds of `runs` calls of `step` after one warm-up; `stages` gets the first timed
// call's per-stage breakdown.
template <typename Step>
double time_runs(int runs, Step step, std::vector<std::pair<std::string, double>>* stages) {
  std::vector<double> totals;
  for (int i = 0; i <= runs; ++i) {
    StageTimer timer;
    const auto t0 = std::chrono::steady_clock::now();
    step();
    const double s = seconds_since(t0);
    if (i == 0) continue;
    totals.push_back(s);
    if (i == 1 && stages) *stages = timer.seconds();
  }
  return median(totals);
}

// Each step's times over `runs` rounds that run every step once in turn, after a warm-up round:
// the shared machine's drift during the measurement then touches all the steps alike.
std::vector<std::vector<double>> time_interleaved(int runs,
                                                  const std::vector<std::function<void()>>& steps) {
  std::vector<std::vector<double>> times(steps.size());
  for (int i = 0; i <= runs; ++i) {
    for (size_t k = 0; k < steps.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      steps[k]();
      const double s = seconds_since(t0);
      if (i > 0) times[k].push_back(s);
    }
  }
  return times;
}

// Adds the Python figures and our speed-up over them to each precision's entry.
void add_python(const nlohmann::json& py, nlohmann::ordered_json& entry, bool memory) {
  if (!py.contains("median_s")) {
    std::cout << "  python reference: not available (python3-torch missing?)\n";
    return;
  }
  const double p = py["median_s"].get<double>();
  entry["python_median_s"] = p;
  if (memory) entry["python_peak_rss_mb"] = py["peak_rss_mb"];
  std::cout << fmt::format("  python reference (fp32)  {:8.3f} s", p);
  if (memory) std::cout << fmt::format(" (peak RSS {:.0f} MB)", py["peak_rss_mb"].get<double>());
  std::cout << "\n";
  for (auto& [precision, e] : entry["ours"].items()) {
    e["speedup"] = p / e["median_s"].get<double>();
    std::cout << fmt::format("  speed-up {}: {:.2f}x\n", precision, e["speedup"].get<double>());
  }
}

// Classical matchers on the same real triple (Middlebury Art, resized): OpenCV's StereoSGBM on
// the narrow and on the wide pair against tri-sgm, time per image.
nlohmann::ordered_json bench_matchers(const BenchOptions& o) {
  const Sample art =
      make_middlebury_dataset(data_root() + "/data/samples/middlebury2005", "", 2.0)->get(0);
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const std::string& size : o.matcher_sizes) {
    const auto [h, w] = parse_size(size);
    const cv::Size target(static_cast<int>(w), static_cast<int>(h));
    Sample s;
    cv::resize(art.left, s.left, target, 0, 0, cv::INTER_AREA);
    cv::resize(art.middle, s.middle, target, 0, 0, cv::INTER_AREA);
    cv::resize(art.right, s.right, target, 0, 0, cv::INTER_AREA);
    s.rig_ratio = 2;  // views 1, 3, 5
    // The methods as infer runs them (the seam): SGBM on each pair, tri-sgm on census and on
    // the learned cost (the bundled network), all over [0, --matcher-maxdisp).
    MethodSettings m;
    m.range = o.matcher_maxdisp;
    std::vector<std::unique_ptr<DisparityMethod>> methods;
    auto add = [&](MethodKind kind, SgbmPair pair, TriSgmCost cost) {
      m.method = kind;
      m.sgbm_pair = pair;
      m.tri_sgm.cost = cost;
      methods.push_back(make_disparity_method(m, [] { return nullptr; }));  // never the network
    };
    add(MethodKind::kSgbm, SgbmPair::kNarrow, TriSgmCost::kCensus);
    add(MethodKind::kSgbm, SgbmPair::kWide, TriSgmCost::kCensus);
    add(MethodKind::kTriSgm, SgbmPair::kNarrow, TriSgmCost::kCensus);
    add(MethodKind::kTriSgm, SgbmPair::kNarrow, TriSgmCost::kLearned);
    std::vector<std::function<void()>> steps;
    for (const auto& method : methods) {
      steps.push_back([&s, &method] { method->predict(s, nullptr, nullptr); });
    }
    const auto times = time_interleaved(o.runs, steps);
    const double t_narrow = median(times[0]), t_wide = median(times[1]), t_tri = median(times[2]),
                 t_learned = median(times[3]);
    // The ratio of each round's two times (run side by side), the median over the rounds.
    std::vector<double> ratios;
    for (size_t i = 0; i < times[0].size(); ++i) ratios.push_back(times[2][i] / times[0][i]);
    const double ratio = median(ratios);
    std::cout << fmt::format(
        "matchers {} maxdisp {}: SGBM narrow {:.3f} s, SGBM wide {:.3f} s, tri-sgm {:.3f} s "
        "({} threads; {:.2f}x SGBM narrow), tri-sgm learned cost {:.3f} s ({:.2f}x census)\n",
        size, o.matcher_maxdisp, t_narrow, t_wide, t_tri, tool_threads(), ratio, t_learned,
        t_learned / t_tri);
    out.push_back({{"size", size},
                   {"maxdisp", o.matcher_maxdisp},
                   {"sgbm_narrow_s", t_narrow},
                   {"sgbm_wide_s", t_wide},
                   {"tri_sgm_s", t_tri},
                   {"tri_sgm_threads", tool_threads()},
                   {"tri_sgm_over_sgbm_narrow", ratio},
                   {"tri_sgm_learned_s", t_learned},
                   {"learned_over_census", t_learned / t_tri}});
  }
  return out;
}

// The network's forward at each of o.sizes and precisions, random weights and views, with its
// stages' times (and the Python reference's where asked).
nlohmann::ordered_json bench_forward(const BenchOptions& o, KernelPath path,
                                     BatchNormStatistics statistics) {
  nlohmann::ordered_json forward = nlohmann::ordered_json::array();
  for (const std::string& size : o.sizes) {
    const auto [h, w] = parse_size(size);
    ModelConfig c;
    c.maxdisp = o.maxdisp;
    torch::manual_seed(0);
    TriStereoNet net(c);
    net->eval();
    net->set_batch_norm_statistics(statistics);
    net->set_kernel_path(path);
    const auto l = torch::rand({1, 3, h, w}), m = torch::rand({1, 3, h, w}),
               r = torch::rand({1, 3, h, w});
    nlohmann::ordered_json entry{{"size", size}, {"maxdisp", o.maxdisp}};
    for (const auto& precision : o.precisions) {
      std::vector<std::pair<std::string, double>> stages;
      const double ours = time_runs(
          o.runs,
          [&] {
            PrecisionScope scope(parse_precision(precision));
            net->predict(l, m, r);
          },
          &stages);
      nlohmann::ordered_json e{{"median_s", ours}, {"peak_rss_mb", peak_rss_mb()}};
      nlohmann::ordered_json st = nlohmann::ordered_json::object();
      for (const auto& [name, sec] : stages) st[name] = sec;
      e["stages_s"] = st;
      entry["ours"][precision] = e;
      std::cout << fmt::format("forward {} maxdisp {} {}: {:.3f} s (peak RSS so far {:.0f} MB)\n",
                               size, o.maxdisp, precision, ours, peak_rss_mb());
      for (const auto& [name, sec] : stages) {
        std::cout << fmt::format("  {:<20} {:8.3f} s\n", name, sec);
      }
    }
    if (o.python) add_python(run_python(h, w, o.maxdisp, o.runs, false), entry, true);
    std::cout << std::flush;  // progress also when piped to a file
    forward.push_back(entry);
  }
  return forward;
}

// One training step (forward, Huber on both heads, Adam) at each of o.train_sizes and precisions.
nlohmann::ordered_json bench_training(const BenchOptions& o, KernelPath path) {
  nlohmann::ordered_json training = nlohmann::ordered_json::array();
  for (const std::string& size : o.train_sizes) {
    const auto [h, w] = parse_size(size);
    nlohmann::ordered_json entry{{"size", size}, {"maxdisp", o.train_maxdisp}};
    for (const auto& precision : o.precisions) {
      ModelConfig c;
      c.maxdisp = o.train_maxdisp;
      torch::manual_seed(0);
      TriStereoNet net(c);
      net->train();
      net->set_kernel_path(path);
      torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(1e-3));
      const auto l = torch::rand({1, 3, h, w}), m = torch::rand({1, 3, h, w}),
                 r = torch::rand({1, 3, h, w});
      const auto gt = torch::rand({1, h, w}) * (o.train_maxdisp - 1);
      const auto valid = torch::ones({1, h, w}, torch::kBool);
      const double ours = time_runs(
          o.runs,
          [&] {
            std::vector<torch::Tensor> outs;
            {
              PrecisionScope scope(parse_precision(precision));
              outs = net->forward(l, m, r);
            }
            const auto loss = 0.5 * huber_loss(outs[0].to(torch::kFloat32), gt, valid) +
                              huber_loss(outs[1].to(torch::kFloat32), gt, valid);
            opt.zero_grad();
            loss.backward();
            opt.step();
          },
          nullptr);
      entry["ours"][precision] = {{"median_s", ours}, {"peak_rss_mb", peak_rss_mb()}};
      std::cout << fmt::format(
          "training step {} maxdisp {} {} (batch 1): {:.3f} s (peak RSS so far {:.0f} MB)\n", size,
          o.train_maxdisp, precision, ours, peak_rss_mb());
    }
    if (o.python) add_python(run_python(h, w, o.train_maxdisp, o.runs, true), entry, false);
    std::cout << std::flush;
    training.push_back(entry);
  }
  return training;
}

void run_bench(const BenchOptions& o) {
  const KernelPath path = parse_kernel_path(o.kernels);
  nlohmann::ordered_json report;
  report["threads"] = at::get_num_threads();
  report["kernels"] = o.kernels;
  report["batch_norm"] = o.batch_norm;
  const BatchNormStatistics statistics = parse_batch_norm_statistics(o.batch_norm);
  std::cout << fmt::format(
      "tristereo bench: {} threads, {} kernels, {} batch-norm statistics, median of {} runs\n",
      at::get_num_threads(), o.kernels, o.batch_norm, o.runs);
  if (!o.matcher_sizes.empty()) report["matchers"] = bench_matchers(o);
  if (!o.process_methods.empty()) {
    ProcessBenchOptions p;
    p.methods = o.process_methods;
    p.runs = o.runs;
    p.frames = o.frames;
    p.maxdisp = o.matcher_maxdisp;
    p.threads = tool_threads();
    report["processes"] = bench_processes(p);
  }
  report["forward"] =
      o.network ? bench_forward(o, path, statistics) : nlohmann::ordered_json::array();
  report["training"] = o.network ? bench_training(o, path) : nlohmann::ordered_json::array();
  if (!o.json.empty()) write_file_atomically(o.json, report.dump(2) + "\n");
}

}  // namespace

void add_bench_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench",
      "time the forward pass (per stage) and a training step, beside the Python research code "
      "(Debian's python3-torch) on the same inputs");
  cmd->add_option("--sizes", o->sizes, "forward sizes, HxW (e.g. 256x512 384x1248 512x960)")
      ->capture_default_str();
  cmd->add_option("--maxdisp", o->maxdisp, "maxdisp of the forward runs")->capture_default_str();
  cmd->add_option("--train-sizes", o->train_sizes, "training-step sizes (e.g. 128x256 256x512)");
  cmd->add_option("--train-maxdisp", o->train_maxdisp, "maxdisp of the training steps")
      ->capture_default_str();
  cmd->add_option("--runs", o->runs,
                  "timed runs per case (after one warm-up; --processes: processes per case)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--precision", o->precisions,
                  "ours in fp32 and/or bf16 (autocast); the Python reference is fp32")
      ->capture_default_str()
      ->check(CLI::IsMember({"fp32", "bf16"}));
  cmd->add_option("--batch-norm", o->batch_norm,
                  "forward runs with each input's own batch-norm statistics (input, the inference "
                  "default) or the running ones (folded into the convolutions)")
      ->check(CLI::IsMember({"input", "running"}))
      ->capture_default_str();
  cmd->add_option("--kernels", o->kernels,
                  "fast, or reference: the plain LibTorch formulation the fast paths are tested "
                  "against")
      ->check(CLI::IsMember({"fast", "reference"}))
      ->capture_default_str();
  cmd->add_flag("!--no-python", o->python, "skip the Python reference");
  cmd->add_flag("!--no-network", o->network, "skip the network's cases (forward, training)");
  cmd->add_option("--matchers", o->matcher_sizes,
                  "sizes (HxW) at which to time the classical matchers on a real triple "
                  "(Middlebury Art, resized): SGBM narrow and wide pair against tri-sgm, run in "
                  "turn in each of --runs rounds; tri-sgm's ratio is the median of the rounds'");
  cmd->add_option("--matcher-maxdisp", o->matcher_maxdisp,
                  "wide-scale disparity range of the matchers (and of every method --processes "
                  "runs)")
      ->capture_default_str()
      ->check(CLI::Range(16, 1024));
  cmd->add_option("--processes", o->process_methods,
                  "methods to time as whole `tristereo infer` processes on a KITTI-size pair and "
                  "a 640x480 triple (the bundled samples): one image a process (median of --runs), "
                  "a stream of --frames frames (frames/s, compute per frame, peak memory) and a "
                  "request's round trip to infer --stdin; run it on an otherwise idle machine")
      ->check(CLI::IsMember(method_names()));
  cmd->add_option("--frames", o->frames, "frames of each stream and requests of --processes")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--json", o->json, "write the figures here");
  cmd->callback([o, &run] { run = [o] { run_bench(*o); }; });
}

}  // namespace tristereo::app
