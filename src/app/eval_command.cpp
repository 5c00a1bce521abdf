// `tristereo eval`: the paper's metrics on a dataset with ground truth.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "classical/sgbm.h"
#include "classical/tri_sgm.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "data/augment.h"
#include "data/batch.h"
#include "data/datasets.h"
#include "data/hint_sampling.h"
#include "data/image_io.h"
#include "eval/html_report.h"
#include "infer/color_map.h"
#include "infer/disparity_method.h"
#include "infer/predictor.h"
#include "metrics/disparity_metrics.h"
#include "metrics/sparsification.h"

namespace fs = std::filesystem;

namespace tristereo::app {

namespace {

struct EvalOptions {
  NetworkOptions network;
  DatasetOptions dataset;
  std::vector<std::string> methods = {"net"};
  std::string json;
  std::string out;     // per-image rows, error maps, colourised predictions
  std::string report;  // one HTML page of them
  int64_t samples = 0;
  std::string precision = "auto";
  bool pair_mode = false;       // feed R as M: the binocular deployment of trinocular data
  double resize = 1;            // views and ground truth resized: a rig with other disparities
  double min_confidence = 0;    // score only pixels at least this confident (net, tri-sgm)
  PredictorSettings predictor;  // the network's (hint source from `hints`)
  std::string hints = "none";   // none | tri-sgm | ground-truth (sampled at hint_density)
  double hint_density = 0.05;
  double matcher_range = 0;  // the classical matchers' range; 0: from the ground truth
  TriSgmOptions tri_sgm;     // its tunable settings; views, ratio, range and fill set per sample
};

nlohmann::ordered_json metrics_json(const DisparityMetrics& m) {
  return {{"epe", m.epe},     {"d1", m.d1},     {"px1", m.px1},     {"mre", m.mre},
          {"pxre1", m.pxre1}, {"bad2", m.bad2}, {"gross", m.gross}, {"pixels", m.pixels}};
}

// One way of computing disparity and what it scored.
struct Method {
  explicit Method(std::unique_ptr<DisparityMethod> m)
      : method(std::move(m)),
        name(method->name()),
        has_confidence(method->has_confidence()),
        pool(has_confidence ? std::make_unique<PooledSparsification>() : nullptr) {}
  std::unique_ptr<DisparityMethod> method;
  std::string name;
  bool has_confidence = false;                 // then the sparsification curve is measured
  std::vector<SparsificationCurve> curves;     // per image
  std::unique_ptr<PooledSparsification> pool;  // all images' pixels as one ranking
  bool sparse = false;    // 0 = no estimate: scored on its estimates only, with their share
  int64_t gt_pixels = 0;  // pixels with ground truth in range (the share's denominator)
  MetricBreakdown total;
  std::vector<DisparityMetrics> per_sample;
  double seconds = 0;  // in predict, all samples
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
};

// The mean over samples (each image weighs the same), as benchmark tables of sets report.
DisparityMetrics mean_over_samples(const std::vector<DisparityMetrics>& v) {
  DisparityMetrics mean;
  const double n = static_cast<double>(std::max<size_t>(v.size(), 1));
  for (const DisparityMetrics& f : v) {
    mean.pixels += f.pixels;
    mean.epe += f.epe / n;
    mean.d1 += f.d1 / n;
    mean.px1 += f.px1 / n;
    mean.mre += f.mre / n;
    mean.pxre1 += f.pxre1 / n;
    mean.bad2 += f.bad2 / n;
    mean.gross += f.gross / n;
  }
  return mean;
}

// One image's curve, and its pixels into the pool: its scored pixels with 0 < d_gt < maxdisp.
void add_image_curve(const cv::Mat& p, const cv::Mat& confidence, const DisparityMap& gt,
                     const cv::Mat& scored, double maxdisp,
                     std::vector<SparsificationCurve>& curves, PooledSparsification& pool) {
  std::vector<float> errors, confidences;
  for (int y = 0; y < p.rows; ++y) {
    for (int x = 0; x < p.cols; ++x) {
      const float d = gt.value.at<float>(y, x);
      if (!scored.at<uint8_t>(y, x) || !(d > 0 && d < maxdisp)) continue;
      errors.push_back(std::abs(p.at<float>(y, x) - d));
      confidences.push_back(confidence.at<float>(y, x));
    }
  }
  pool.add(errors, confidences);
  curves.push_back(errors.empty() ? sparsification_curve({0.f}, {0.f})
                                  : sparsification_curve(errors, confidences));
}

// The methods to evaluate (sgbm on both pairs and tri-sgm on each pair alone too, for triples:
// what the third view adds, measured); `maxdisp` becomes the network's when one is evaluated.
std::vector<Method> make_methods(const EvalOptions& o, bool binocular, double& maxdisp) {
  MethodSettings base;
  base.ratio = o.network.config.ratio;
  base.range = o.matcher_range;
  base.tri_sgm = o.tri_sgm;
  base.tri_sgm.fill = o.min_confidence <= 0;  // unfilled: the caller keeps the confident pixels
  auto network = [&o] {
    const Precision precision = parse_precision(o.precision);
    NetworkOptions network = o.network;
    if (network.weights.empty()) network.weights = bundled_weights_path();
    spdlog::info("net: {}, precision {}", network.weights, precision_name(precision));
    if (o.hints != "ground-truth") parse_hint_source(o.hints);  // names a bad value
    auto predictor = std::make_shared<Predictor>(make_network(network), precision,
                                                 predictor_settings(o.predictor, o.hints));
    add_pair_network(*predictor, o.network);
    return predictor;
  };
  std::vector<Method> methods;
  auto add = [&](MethodSettings m) { methods.emplace_back(make_disparity_method(m, network)); };
  for (const std::string& name : o.methods) {
    MethodSettings m = base;
    m.method = name;
    if (name == "sgbm") {
      for (SgbmPair pair : binocular ? std::vector<SgbmPair>{SgbmPair::kWide}
                                     : std::vector<SgbmPair>{SgbmPair::kWide, SgbmPair::kNarrow}) {
        m.sgbm_pair = pair;
        add(m);
      }
    } else if (name == "tri-sgm") {
      // A stereo pair's tri-sgm is its wide pair's.
      for (TriSgmViews views :
           binocular ? std::vector<TriSgmViews>{TriSgmViews::kBoth}
                     : std::vector<TriSgmViews>{TriSgmViews::kBoth, TriSgmViews::kWide,
                                                TriSgmViews::kNarrow}) {
        m.tri_sgm.views = views;
        add(m);
      }
    } else {
      add(m);
      if (name == "net") maxdisp = methods.back().method->maxdisp();
    }
  }
  for (Method& m : methods) m.sparse = o.min_confidence > 0 && m.has_confidence;
  return methods;
}

// Prints a sparsification curve (the mean over images, or all pixels pooled) and returns it.
nlohmann::ordered_json print_sparsification(const SparsificationCurve& c, const std::string& over) {
  std::string line = fmt::format("sparsification (EPE of the most confident x %, {}):", over);
  nlohmann::ordered_json curve = nlohmann::ordered_json::array();
  for (size_t i = 0; i < c.fractions.size(); ++i) {
    line += fmt::format(" {:.0f}% {:.2f}", 100 * c.fractions[i], c.epe[i]);
    curve.push_back({{"fraction", c.fractions[i]}, {"epe", c.epe[i]}, {"oracle", c.oracle[i]}});
  }
  std::cout << line
            << fmt::format("\nsparsification area, {} {:.3f} (oracle {:.3f})\n", over, c.area,
                           c.oracle_area);
  return {{"area", c.area}, {"oracle_area", c.oracle_area}, {"curve", curve}};
}

void print_method(const Method& m, nlohmann::ordered_json& j) {
  const double per_image =
      m.seconds / static_cast<double>(std::max<size_t>(1, m.per_sample.size()));
  std::cout << fmt::format("\n{}\n{:<9} {:>10} {:>8} {:>8} {:>8} {:>8} {:>9} {:>8} {:>8}\n", m.name,
                           "range", "pixels", "EPE", "D1 %", "px-1 %", "MRE", "px-re-1 %",
                           "bad-2 %", ">20px %");
  nlohmann::ordered_json out;
  auto print = [&](const std::string& name, const DisparityMetrics& d) {
    std::cout << fmt::format(
        "{:<9} {:>10} {:>8.3f} {:>8.2f} {:>8.2f} {:>8.4f} {:>9.2f} {:>8.2f} {:>8.2f}\n", name,
        d.pixels, d.epe, d.d1, d.px1, d.mre, d.pxre1, d.bad2, d.gross);
    out[name] = metrics_json(d);
  };
  print("all", finalize(m.total.all));
  for (int r = 0; r < 3; ++r) print(range_name(r), finalize(m.total.ranges[r]));
  print("mean/img", mean_over_samples(m.per_sample));
  std::cout << fmt::format("{:.2f} s per image (in this process, the method's work)\n", per_image);
  out["seconds_per_image"] = per_image;
  if (!m.curves.empty()) {
    out["sparsification"] = print_sparsification(SparsificationCurve::mean(m.curves), "mean/img");
  }
  if (m.pool && m.pool->pixels() > 0) {
    out["sparsification_all"] = print_sparsification(m.pool->curve(), "all pixels");
  }
  if (m.sparse) {
    const double kept = 100.0 * m.total.all.pixels / std::max<double>(1.0, m.gt_pixels);
    std::cout << fmt::format("estimates on {:.2f} % of the pixels with ground truth\n", kept);
    out["kept_percent"] = kept;
  }
  out["samples"] = m.rows;
  j[m.name] = out;
}

// --report: the page of html_report, its means over images those --json gives as mean/img.
void write_report(const EvalOptions& o, const std::vector<Method>& methods,
                  std::vector<ReportImage> images) {
  std::vector<ReportMethod> summary;
  for (const Method& m : methods) {
    ReportMethod r{m.name, mean_over_samples(m.per_sample), {}};
    if (m.pool && m.pool->pixels() > 0) r.sparsification = m.pool->curve();
    summary.push_back(std::move(r));
  }
  ReportOptions ro;
  ro.title = fmt::format("tristereo eval: {}{}", o.dataset.kind, o.pair_mode ? ", pair mode" : "");
  write_file_atomically(o.report, html_report(summary, std::move(images), ro));
  spdlog::info("wrote {}", o.report);
}

void run_eval(const EvalOptions& o) {
  const auto data = make_dataset(o.dataset);
  const int64_t n = o.samples > 0 ? std::min<int64_t>(o.samples, data->size())
                                  : static_cast<int64_t>(data->size());
  if (n == 0) throw Error("eval: the dataset is empty");
  // Metrics over 0 < d_gt < maxdisp: the weights' maxdisp, or --maxdisp without a network.
  double maxdisp = static_cast<double>(o.network.config.maxdisp);
  std::vector<Method> methods =
      make_methods(o, o.pair_mode || data->test_view(0).binocular, maxdisp);
  if (!o.out.empty()) fs::create_directories(o.out);
  std::string csv = "method,id,pixels,epe,d1,px1,mre,pxre1,bad2,gross\n";
  std::vector<ReportImage> report;  // with --report: every image's views and metrics
  {
    ProgressBar bar("eval " + o.dataset.kind, n, "samples");
    for (int64_t i = 0; i < n; ++i) {
      Sample s = data->test_view(static_cast<size_t>(i));
      if (!s.has_ground_truth()) throw Error(s.id + ": no ground truth to evaluate against");
      if (o.pair_mode) s.make_pair();
      if (o.resize != 1) s = rescale(s, o.resize);
      if (o.hints == "ground-truth") {
        // The same hints for every run of one sample: seeded by its index.
        std::mt19937_64 rng(static_cast<uint64_t>(i) + 1);
        HintSampling hs;
        hs.density = o.hint_density;
        hs.maxdisp = maxdisp;
        s.hints = sample_hints(s.disparity, hs, rng);
      }
      const cv::Mat scorable =
          (s.disparity.valid != 0) & (s.disparity.value > 0) & (s.disparity.value < maxdisp);
      if (cv::countNonZero(scorable) == 0) {
        // Its metrics would read 0 px over 0 pixels, and pull the mean over images down.
        throw Error(fmt::format(
            "{}: no ground-truth pixel with 0 < d < {} (an empty or unreadable disparity file, "
            "or a wrong --middlebury-scale)",
            s.id, maxdisp));
      }
      std::string shown;
      ReportImage image{s.id, s.left, {}};
      for (Method& m : methods) {
        cv::Mat confidence;
        const auto t0 = std::chrono::steady_clock::now();
        cv::Mat p = m.method->predict(s, nullptr, m.has_confidence ? &confidence : nullptr);
        m.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (m.sparse) p.setTo(0, confidence < o.min_confidence);
        // A new mask for a sparse method (assigning an expression to a header that shares the
        // ground truth's buffer would overwrite it).
        cv::Mat scored;
        if (m.sparse) {
          const cv::Mat in_range = (s.disparity.value > 0) & (s.disparity.value < maxdisp);
          m.gt_pixels += cv::countNonZero((s.disparity.valid != 0) & in_range);
          scored = ((s.disparity.valid != 0) & (p > 0)) / 255;
        } else {
          scored = s.disparity.valid;
        }
        const MetricBreakdown b = measure_disparity(
            map_to_tensor(p), map_to_tensor(s.disparity.value), map_to_tensor(scored), maxdisp);
        m.total.add(b);
        if (m.has_confidence) {
          add_image_curve(p, confidence, s.disparity, scored, maxdisp, m.curves, *m.pool);
        }
        const DisparityMetrics f = finalize(b.all);
        m.per_sample.push_back(f);
        nlohmann::ordered_json row = metrics_json(f);
        row["id"] = s.id;
        m.rows.push_back(row);
        csv += fmt::format("{},{},{},{:.4f},{:.3f},{:.3f},{:.4f},{:.3f},{:.3f},{:.3f}\n", m.name,
                           s.id, f.pixels, f.epe, f.d1, f.px1, f.mre, f.pxre1, f.bad2, f.gross);
        shown += fmt::format(" {} {:.2f}", m.name, f.epe);
        if (!o.out.empty() || !o.report.empty()) {
          const DisparityMap d{p, cv::Mat(p.size(), CV_8U, cv::Scalar(1))};
          ReportMethodImage view{m.name, colorize_disparity_with_legend(d, maxdisp),
                                 error_map(p, s.disparity), f};
          if (!o.out.empty()) {
            const std::string stem = s.id + (m.name == "net" ? "" : "_" + m.name);
            write_png((fs::path(o.out) / (stem + "_error.png")).string(), view.error);
            write_png((fs::path(o.out) / (stem + "_disparity.png")).string(), view.disparity);
          }
          if (!o.report.empty()) image.methods.push_back(std::move(view));
        }
      }
      if (!o.report.empty()) report.push_back(std::move(image));
      bar.advance(1, s.id + " EPE" + shown);
    }
  }
  std::cout << fmt::format("{} ({} samples{}), metrics over 0 < d_gt < {}\n", o.dataset.kind, n,
                           o.resize != 1 ? fmt::format(", resized x{}", o.resize) : "", maxdisp);
  nlohmann::ordered_json j;
  for (const Method& m : methods) print_method(m, j);
  if (methods.size() > 1) {
    const Method* best = nullptr;
    for (const Method& m : methods) {
      if (m.name.rfind("sgbm", 0) != 0) continue;
      if (!best || mean_over_samples(m.per_sample).epe < mean_over_samples(best->per_sample).epe)
        best = &m;
    }
    if (best) {
      std::cout << fmt::format("\nSGBM's better pair by mean EPE: {}\n", best->name);
      j["sgbm_best"] = best->name;
    }
  }
  j["note"] = fmt::format(
      "pixels with 0 < d_gt < {}; ranges are thirds of [0, {}) in d_gt; mean/img is the mean "
      "over samples; MRE a fraction (mean |e| / d_gt); px-re-1 the percentage of pixels with "
      "|e| / d_gt >= 1",
      maxdisp, maxdisp);
  j["resize"] = o.resize;
  if (!o.json.empty()) write_file_atomically(o.json, j.dump(2) + "\n");
  if (!o.out.empty()) write_file_atomically((fs::path(o.out) / "per_image.csv").string(), csv);
  if (!o.report.empty()) write_report(o, methods, std::move(report));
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
      ->capture_default_str()
      ->check(above(0));
  o->network.add_to(*cmd, /*weights_required=*/false);
  o->network.add_pair_weights_to(*cmd);
  cmd->add_option(
         "--method", o->methods,
         "net (the network; --weights, default the bundled ones), sgbm (OpenCV "
         "StereoSGBM on the wide pair and on the narrow pair x r), tri-sgm (multi-baseline "
         "SGM on both pairs, and on each pair alone); SGBM and tri-sgm take their range "
         "from the ground truth and fill holes along rows; several methods are "
         "evaluated on the same pixels")
      ->capture_default_str();
  cmd->add_option("--json", o->json, "write the metrics (overall, per range, per image) here");
  cmd->add_option("--out", o->out,
                  "folder for per_image.csv, KITTI-style error maps and colourised predictions");
  cmd->add_option("--report", o->report,
                  "one self-contained HTML page: per image (worst first) the Left view and each "
                  "method's colourised disparity and error map with its metrics, the summary "
                  "table and the sparsification curves");
  cmd->add_option("--samples", o->samples, "evaluate only the first N samples")->check(at_least(1));
  cmd->add_flag("--pair-mode", o->pair_mode,
                "evaluate triples as stereo pairs (L, R; R fed as M, ratio 1): the binocular "
                "deployment, to measure what the middle view adds");
  cmd->add_option("--resize", o->resize,
                  "resize the views and the ground truth (disparities with them) by this factor "
                  "before every method: e.g. 0.5 measures a rig whose disparities are half as "
                  "large")
      ->check(between(kMinRescale, kMaxRescale))
      ->capture_default_str();
  add_precision_option(*cmd, o->precision, " (the network)")->capture_default_str();
  add_min_confidence_option(*cmd, o->min_confidence,
                            "net and tri-sgm: score only their pixels at least this confident "
                            "(tri-sgm unfilled), and report their share: e.g. the quality of proxy "
                            "labels");
  add_predictor_options(*cmd, o->predictor, o->hints,
                        ", or ground-truth (a random share of its pixels, --hint-density)");
  cmd->add_option("--hint-density", o->hint_density,
                  "net with --hints ground-truth: the share of the ground-truth pixels given as "
                  "hints (what a LiDAR of that density would buy)")
      ->capture_default_str()
      ->check(between(0.0, 1.0));
  cmd->add_option("--matcher-range", o->matcher_range,
                  "sgbm and tri-sgm: search [0, N) px on the wide scale (rounded up to 16) "
                  "instead of a range from each image's ground truth: the network's range, for a "
                  "comparison at the same range")
      ->check(between(0.0, 1024.0));
  add_tri_sgm_options(*cmd, o->tri_sgm);
  cmd->callback([o, &run] { run = [o] { run_eval(*o); }; });
}

}  // namespace tristereo::app
