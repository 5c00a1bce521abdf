// `tristereo eval`: the paper's metrics on a dataset with ground truth.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "data/batch.h"
#include "data/datasets.h"
#include "data/image_io.h"
#include "infer/color_map.h"
#include "infer/predictor.h"
#include "metrics/disparity_metrics.h"
#include "model/autocast.h"

namespace fs = std::filesystem;

namespace tristereo::app {

namespace {

struct EvalOptions {
  NetworkOptions network;
  DatasetOptions dataset;
  std::string json;
  std::string out;  // per-image rows, error maps, colourised predictions
  int64_t samples = 0;
  std::string precision = "auto";
};

nlohmann::ordered_json metrics_json(const DisparityMetrics& m) {
  return {{"epe", m.epe}, {"d1", m.d1},       {"px1", m.px1},
          {"mre", m.mre}, {"pxre1", m.pxre1}, {"pixels", m.pixels}};
}

void run_eval(const EvalOptions& o) {
  TriStereoNet net = make_network(o.network);
  net->eval();
  const Precision precision = parse_precision(o.precision);
  spdlog::info("precision {}", precision_name(precision));
  const auto data = make_dataset(o.dataset);
  const int64_t n = o.samples > 0 ? std::min<int64_t>(o.samples, data->size())
                                  : static_cast<int64_t>(data->size());
  const double maxdisp = static_cast<double>(net->config().maxdisp);
  if (!o.out.empty()) fs::create_directories(o.out);
  MetricBreakdown total;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  std::string csv = "id,pixels,epe,d1,px1,mre,pxre1\n";
  {
    ProgressBar bar("eval " + o.dataset.kind, n, "samples");
    for (int64_t i = 0; i < n; ++i) {
      const Sample s = data->test_view(static_cast<size_t>(i));
      if (!s.has_ground_truth()) throw Error(s.id + ": no ground truth to evaluate against");
      const Batch b = make_batch({s});
      torch::Tensor pred;
      {
        Bf16Autocast autocast(precision == Precision::kBf16);
        pred = net->predict(b.left, b.middle, b.right)[0];
      }
      const MetricBreakdown m = measure_disparity(pred, b.disparity[0], b.valid[0], maxdisp);
      total.add(m);
      const DisparityMetrics f = finalize(m.all);
      nlohmann::ordered_json row = metrics_json(f);
      row["id"] = s.id;
      rows.push_back(row);
      csv += fmt::format("{},{},{:.4f},{:.3f},{:.3f},{:.3f},{:.3f}\n", s.id, f.pixels, f.epe, f.d1,
                         f.px1, f.mre, f.pxre1);
      if (!o.out.empty()) {
        const cv::Mat p = tensor_to_mat(pred);
        write_png((fs::path(o.out) / (s.id + "_error.png")).string(), error_map(p, s.disparity));
        DisparityMap shown{p, cv::Mat(p.size(), CV_8U, cv::Scalar(1))};
        write_png((fs::path(o.out) / (s.id + "_disparity.png")).string(),
                  colorize_disparity_with_legend(shown, maxdisp));
      }
      bar.advance(1, fmt::format("{} EPE {:.2f}", s.id, f.epe));
    }
  }
  std::cout << fmt::format("{} ({} samples), maxdisp {}, variant {}\n", o.dataset.kind, n, maxdisp,
                           net->config().variant);
  std::cout << fmt::format("{:<8} {:>10} {:>8} {:>8} {:>8} {:>8} {:>9}\n", "range", "pixels", "EPE",
                           "D1 %", "px-1 %", "MRE %", "px-re-1 %");
  nlohmann::ordered_json j;
  auto print = [&](const std::string& name, const MetricSums& sums) {
    const DisparityMetrics m = finalize(sums);
    std::cout << fmt::format("{:<8} {:>10} {:>8.3f} {:>8.2f} {:>8.2f} {:>8.2f} {:>9.2f}\n", name,
                             m.pixels, m.epe, m.d1, m.px1, m.mre, m.pxre1);
    j[name] = metrics_json(m);
  };
  print("all", total.all);
  for (int r = 0; r < 3; ++r) print(range_name(r), total.ranges[r]);
  j["samples"] = rows;
  j["note"] = fmt::format(
      "pixels with 0 < d_gt < {}; ranges are thirds of [0, {}) in d_gt; "
      "MRE and px-re-1 (relative error >= 1 %) in percent",
      maxdisp, maxdisp);
  if (!o.json.empty()) write_file_atomically(o.json, j.dump(2) + "\n");
  if (!o.out.empty()) write_file_atomically((fs::path(o.out) / "per_image.csv").string(), csv);
}

}  // namespace

void add_eval_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "EPE, D1, px-1, MRE, px-re-1 overall and per depth range on a dataset");
  cmd->add_option("--dataset", o->dataset.kind, "carla | kitti | middlebury | eisats | folder")
      ->required();
  cmd->add_option("--root", o->dataset.root, "data root")->required();
  cmd->add_option("--list", o->dataset.list, "list file (middlebury: optional)");
  cmd->add_option("--middlebury-scale", o->dataset.middlebury_scale,
                  "divisor of Middlebury 8-bit disparities (half size: 2)")
      ->capture_default_str();
  o->network.add_to(*cmd, /*weights_required=*/true);
  cmd->add_option("--json", o->json, "write the metrics (overall, per range, per image) here");
  cmd->add_option("--out", o->out,
                  "folder for per_image.csv, KITTI-style error maps and colourised predictions");
  cmd->add_option("--samples", o->samples, "evaluate only the first N samples");
  cmd->add_option("--precision", o->precision, "fp32, bf16 or auto (bf16 where native)")
      ->capture_default_str();
  cmd->callback([o, &run] { run = [o] { run_eval(*o); }; });
}

}  // namespace tristereo::app
