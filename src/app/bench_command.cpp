// `tristereo bench`: forward and training-step times, per stage, against the Python research
// code run on the same machine in the same invocation.

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_util.h"
#include "loss/losses.h"
#include "model/autocast.h"
#include "model/kernel_path.h"
#include "model/mac_counter.h"

namespace tristereo::app {

namespace {

const std::string kSourceDir = TRISTEREO_DATA_DIR;

struct BenchOptions {
  std::vector<std::string> sizes = {"256x512"};
  std::vector<std::string> train_sizes;
  int64_t maxdisp = 192;
  int64_t train_maxdisp = 96;
  int runs = 3;
  std::string precision = "fp32";
  std::string kernels = "fast";
  bool python = true;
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
  const std::string cmd = fmt::format(
      "/usr/bin/python3 {}/bench/python_reference_bench.py --height {} --width {} --maxdisp {} "
      "--runs {} --threads {}{} 2>/dev/null",
      kSourceDir, h, w, maxdisp, runs, at::get_num_threads(), train ? " --train" : "");
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return {};
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  if (pclose(pipe) != 0 || out.empty()) return {};
  try {
    return nlohmann::json::parse(out);
  } catch (...) {
    return {};
  }
}

void run_bench(const BenchOptions& o) {
  const bool bf16 = o.precision == "bf16";
  if (!bf16 && o.precision != "fp32") throw Error("--precision: expected fp32 or bf16");
  if (o.kernels != "fast" && o.kernels != "reference") {
    throw Error("--kernels: expected fast or reference");
  }
  KernelPathScope path(o.kernels == "fast" ? KernelPath::kFast : KernelPath::kReference);
  nlohmann::ordered_json report;
  report["threads"] = at::get_num_threads();
  report["precision"] = o.precision;
  report["kernels"] = o.kernels;
  nlohmann::ordered_json forward = nlohmann::ordered_json::array();
  std::cout << fmt::format("tristereo bench: {} threads, {}, {} kernels, median of {} runs\n",
                           at::get_num_threads(), o.precision, o.kernels, o.runs);
  for (const std::string& size : o.sizes) {
    const auto [h, w] = parse_size(size);
    ModelConfig c;
    c.maxdisp = o.maxdisp;
    torch::manual_seed(0);
    TriStereoNet net(c);
    net->eval();
    const auto l = torch::rand({1, 3, h, w}), m = torch::rand({1, 3, h, w}),
               r = torch::rand({1, 3, h, w});
    std::vector<double> totals;
    std::vector<std::pair<std::string, double>> stages;
    for (int i = 0; i <= o.runs; ++i) {  // the first run warms up
      StageTimer timer;
      const auto t0 = std::chrono::steady_clock::now();
      {
        Bf16Autocast autocast(bf16);
        net->predict(l, m, r);
      }
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (i == 0) continue;
      totals.push_back(s);
      if (i == 1) stages = timer.seconds();  // one representative breakdown
    }
    const double ours = median(totals);
    nlohmann::ordered_json e{
        {"size", size}, {"maxdisp", o.maxdisp}, {"median_s", ours}, {"peak_rss_mb", peak_rss_mb()}};
    nlohmann::ordered_json st = nlohmann::ordered_json::object();
    for (const auto& [name, s] : stages) st[name] = s;
    e["stages_s"] = st;
    std::cout << fmt::format("forward {} maxdisp {}: {:.3f} s (peak RSS so far {:.0f} MB)\n", size,
                             o.maxdisp, ours, peak_rss_mb());
    for (const auto& [name, s] : stages) std::cout << fmt::format("  {:<20} {:8.3f} s\n", name, s);
    if (o.python) {
      const auto py = run_python(h, w, o.maxdisp, o.runs, false);
      if (py.contains("median_s")) {
        const double p = py["median_s"].get<double>();
        e["python_median_s"] = p;
        e["python_peak_rss_mb"] = py["peak_rss_mb"];
        e["speedup"] = p / ours;
        std::cout << fmt::format("  python reference  {:8.3f} s (peak RSS {:.0f} MB): {:.2f}x\n", p,
                                 py["peak_rss_mb"].get<double>(), p / ours);
      } else {
        std::cout << "  python reference: not available (python3-torch missing?)\n";
      }
    }
    forward.push_back(e);
  }
  report["forward"] = forward;
  nlohmann::ordered_json training = nlohmann::ordered_json::array();
  for (const std::string& size : o.train_sizes) {
    const auto [h, w] = parse_size(size);
    ModelConfig c;
    c.maxdisp = o.train_maxdisp;
    torch::manual_seed(0);
    TriStereoNet net(c);
    net->train();
    torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(1e-3));
    const auto l = torch::rand({1, 3, h, w}), m = torch::rand({1, 3, h, w}),
               r = torch::rand({1, 3, h, w});
    const auto gt = torch::rand({1, h, w}) * (o.train_maxdisp - 1);
    const auto valid = torch::ones({1, h, w}, torch::kBool);
    std::vector<double> totals, forwards;
    for (int i = 0; i <= o.runs; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<torch::Tensor> outs;
      {
        Bf16Autocast autocast(bf16);
        outs = net->forward(l, m, r);
      }
      if (i)
        forwards.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      const auto loss = 0.5 * huber_loss(outs[0].to(torch::kFloat32), gt, valid) +
                        huber_loss(outs[1].to(torch::kFloat32), gt, valid);
      opt.zero_grad();
      loss.backward();
      opt.step();
      if (i)
        totals.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const double ours = median(totals);
    nlohmann::ordered_json e{{"size", size},
                             {"maxdisp", o.train_maxdisp},
                             {"median_s", ours},
                             {"forward_median_s", median(forwards)},
                             {"peak_rss_mb", peak_rss_mb()}};
    std::cout << fmt::format(
        "training step {} maxdisp {} (batch 1): {:.3f} s (forward {:.3f} s; peak RSS so far {:.0f} "
        "MB)\n",
        size, o.train_maxdisp, ours, median(forwards), peak_rss_mb());
    if (o.python) {
      const auto py = run_python(h, w, o.train_maxdisp, o.runs, true);
      if (py.contains("median_s")) {
        const double p = py["median_s"].get<double>();
        e["python_median_s"] = p;
        e["speedup"] = p / ours;
        std::cout << fmt::format("  python reference  {:8.3f} s: {:.2f}x\n", p, p / ours);
      }
    }
    training.push_back(e);
  }
  report["training"] = training;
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
  cmd->add_option("--runs", o->runs, "timed runs per case (after one warm-up)")
      ->capture_default_str();
  cmd->add_option("--precision", o->precision, "fp32 or bf16 (autocast)")->capture_default_str();
  cmd->add_option("--kernels", o->kernels,
                  "fast, or reference: the plain LibTorch formulation the fast paths are tested "
                  "against")
      ->capture_default_str();
  cmd->add_flag("!--no-python", o->python, "skip the Python reference");
  cmd->add_option("--json", o->json, "write the figures here");
  cmd->callback([o, &run] { run = [o] { run_bench(*o); }; });
}

}  // namespace tristereo::app
