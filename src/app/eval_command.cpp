// `tristereo eval`: the paper's metrics on a dataset with ground truth.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "app/commands.h"
#include "classical/sgbm.h"
#include "classical/tri_sgm.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/output_target.h"
#include "core/progress.h"
#include "data/augment.h"
#include "data/datasets.h"
#include "data/image_io.h"
#include "data/shard.h"
#include "eval/evaluation.h"
#include "eval/html_report.h"
#include "eval/score_file.h"
#include "infer/color_map.h"
#include "infer/cost_network_file.h"
#include "infer/disparity_method.h"
#include "infer/method_options.h"
#include "infer/network_method.h"
#include "infer/predictor.h"
#include "metrics/disparity_metrics.h"
#include "model/tristereo_net.h"

namespace fs = std::filesystem;

namespace tristereo::app {

namespace {

struct EvalOptions {
  NetworkOptions network;
  DatasetOptions dataset;
  std::vector<std::string> methods = {method_name(MethodKind::kNet)};
  std::string json;
  std::string out;     // per-image rows, error maps, colourised predictions
  std::string report;  // one HTML page of them
  int64_t samples = 0;
  std::string precision = "auto";
  bool pair_mode = false;       // feed R as M: the binocular deployment of trinocular data
  bool sequence = false;        // the samples are a sequence's frames: flicker
  bool seed_range = false;      // with sequence: classical ranges from the previous frame
  double resize = 1;            // views and ground truth resized: a rig with other disparities
  double min_confidence = 0;    // score only pixels at least this confident (net, tri-sgm)
  PredictorSettings predictor;  // the network's (hint source from `hints`)
  std::string hints = kDefaultHints;  // tri-sgm | none | ground-truth (at hint_density)
  double hint_density = 0.05;
  double matcher_range = 0;  // the classical matchers' range; 0: from the ground truth
  // The classical methods' settings (infer/method_options.h); the method, views, pair, range and
  // fill set per variant and sample.
  MethodSettings matcher = front_end_method_settings();
  std::string middlebury_views;    // --middlebury-views L,M,R: another rig's triple of a set
  std::string shard;               // --shard K/N: the K-th of N parts of the samples
  std::vector<std::string> merge;  // --merge DIR...: the shards' --out folders, combined
};

// --middlebury-views: the dataset's views, whose spacing is the rig's ratio; a --ratio that
// contradicts it is an error.
void apply_middlebury_views(EvalOptions& o) {
  if (o.middlebury_views.empty()) return;
  if (o.dataset.kind != "middlebury") {
    throw Error("--middlebury-views is for --dataset middlebury, not " + o.dataset.kind);
  }
  o.dataset.middlebury_views = parse_middlebury_views(o.middlebury_views);
  o.network.check_ratio_matches(middlebury_views_ratio(o.dataset.middlebury_views),
                                "--middlebury-views " + o.middlebury_views);
}

// The ratio triples run at: the views' where --middlebury-views names them, else 0 (--ratio or
// each method's own).
double views_ratio(const EvalOptions& o) {
  return o.middlebury_views.empty() ? 0 : middlebury_views_ratio(o.dataset.middlebury_views);
}

nlohmann::ordered_json metrics_json(const DisparityMetrics& m) {
  return {{"epe", m.epe},     {"d1", m.d1},     {"px1", m.px1},     {"mre", m.mre},
          {"pxre1", m.pxre1}, {"bad2", m.bad2}, {"gross", m.gross}, {"pixels", m.pixels}};
}

// The methods to evaluate (sgbm on both pairs and tri-sgm on each pair alone too, for triples:
// what the third view adds, measured); `maxdisp` becomes the network's when one is evaluated.
std::vector<std::unique_ptr<DisparityMethod>> make_methods(const EvalOptions& o, bool binocular,
                                                           double& maxdisp) {
  MethodSettings base = o.matcher;
  base.range = o.matcher_range;
  base.tri_sgm.fill = o.min_confidence <= 0;  // unfilled: the confident pixels are scored
  auto network = [&o] {
    const Precision precision = parse_precision(o.precision);
    NetworkOptions network = o.network;
    if (network.weights.empty()) network.weights = bundled_weights_path();
    spdlog::info("net: {}, precision {}", network.weights, precision_name(precision));
    if (o.hints != "ground-truth") parse_hint_source(o.hints);  // names a bad value
    return network_method(std::make_shared<Predictor>(make_network(network), precision,
                                                      predictor_settings(o.predictor, o.hints),
                                                      deployment_networks_of(o.network)));
  };
  std::vector<std::unique_ptr<DisparityMethod>> methods;
  auto add = [&](const MethodSettings& m) { methods.push_back(make_disparity_method(m, network)); };
  for (const std::string& name : o.methods) {
    MethodSettings m = base;
    m.method = parse_method(name);
    for (const MethodSettings& variant : eval_variants(m, binocular)) add(variant);
    if (m.method == MethodKind::kNet) maxdisp = methods.back()->maxdisp();
  }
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

void print_method(const MethodScore& m, nlohmann::ordered_json& j) {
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
  print("mean/img", m.mean_over_samples());
  std::cout << fmt::format("{:.2f} s per image (in this process, the method's work)\n", per_image);
  out["seconds_per_image"] = per_image;
  if (!m.curves.empty()) {
    out["sparsification"] = print_sparsification(SparsificationCurve::mean(m.curves), "mean/img");
  }
  if (m.pool && m.pool->pixels() > 0) {
    out["sparsification_all"] = print_sparsification(m.pool->curve(), "all pixels");
  }
  if (m.flicker.pixels > 0) {
    const Flicker f = finalize(m.flicker);
    std::cout << fmt::format(
        "flicker {:.3f} px, {:.2f} % of the pixels by more than 1 px ({} "
        "pixel pairs of consecutive frames)\n",
        f.mean, f.over_1px, f.pixels);
    out["flicker"] = {{"mean", f.mean}, {"over_1px", f.over_1px}, {"pixels", f.pixels}};
  }
  if (m.sparse) {
    const double kept = 100.0 * m.total.all.pixels / std::max<double>(1.0, m.gt_pixels);
    std::cout << fmt::format("estimates on {:.2f} % of the pixels with ground truth\n", kept);
    out["kept_percent"] = kept;
  }
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (size_t i = 0; i < m.per_sample.size(); ++i) {
    nlohmann::ordered_json row = metrics_json(m.per_sample[i]);
    row["id"] = m.ids[i];
    rows.push_back(row);
  }
  out["samples"] = rows;
  j[m.name] = out;
}

// --report: the page of html_report, its means over images those --json gives as mean/img.
void write_report(const std::string& path, const ScoredRun& run, std::vector<ReportImage> images) {
  std::vector<ReportMethod> summary;
  for (const MethodScore& m : run.methods) {
    ReportMethod r{m.name, m.mean_over_samples(), {}};
    if (m.pool && m.pool->pixels() > 0) r.sparsification = m.pool->curve();
    summary.push_back(std::move(r));
  }
  ReportOptions ro;
  ro.title = fmt::format("tristereo eval: {}{}", run.dataset, run.pair_mode ? ", pair mode" : "");
  write_file_atomically(path, html_report(summary, std::move(images), ro));
  spdlog::info("wrote {}", path);
}

// The stem of a sample's images of one method in --out: ID_METHOD (the network's: ID).
std::string sample_file_stem(const std::string& id, const std::string& method) {
  return id + (method == method_name(MethodKind::kNet) ? "" : "_" + method);
}

// A sample's image in --out, as SampleWriter wrote it (8-bit RGB).
cv::Mat read_written_image(const fs::path& file) {
  cv::Mat image = read_image_as_stored(file.string());
  if (image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
  return image;
}

// The page's images of a sample scored by a shard, from the files its --out holds.
ReportImage written_report_image(const fs::path& out, const ScoredRun& run, size_t sample) {
  const std::string& id = run.methods.front().ids[sample];
  ReportImage image{id, read_written_image(out / (id + "_left.png")), {}};
  for (const MethodScore& m : run.methods) {
    const std::string stem = sample_file_stem(id, m.name);
    image.methods.push_back({m.name, read_written_image(out / (stem + "_disparity.png")),
                             read_written_image(out / (stem + "_error.png")),
                             m.per_sample[sample]});
  }
  return image;
}

// Each sample's files and page entry as it is scored (--out, --report), and its progress; the
// scores' files are write_scores'.
class SampleWriter {
 public:
  SampleWriter(const EvalOptions& o, const std::vector<std::unique_ptr<DisparityMethod>>& methods,
               double maxdisp, int64_t samples)
      : o_(o), maxdisp_(maxdisp), bar_("eval " + o.dataset.kind, samples, "samples") {
    for (const auto& m : methods) names_.push_back(m->name());
    if (!o.out.empty()) fs::create_directories(o.out);
  }
  void operator()(const Sample& s, const std::vector<SampleResult>& results) {
    std::string shown;
    ReportImage image{s.id, s.left, {}};
    for (size_t k = 0; k < results.size(); ++k) {
      const std::string& name = names_[k];
      const DisparityMetrics& f = results[k].metrics;
      shown += fmt::format(" {} {:.2f}", name, f.epe);
      if (o_.out.empty() && o_.report.empty()) continue;
      const cv::Mat& p = results[k].disparity;
      const DisparityMap d{p, cv::Mat(p.size(), CV_8U, cv::Scalar(1))};
      ReportMethodImage view{name, colorize_disparity_with_legend(d, maxdisp_),
                             error_map(p, s.disparity), f};
      if (!o_.out.empty()) {  // what eval --merge --report builds the page from
        if (k == 0) write_png((fs::path(o_.out) / (s.id + "_left.png")).string(), s.left);
        const std::string stem = sample_file_stem(s.id, name);
        write_png((fs::path(o_.out) / (stem + "_error.png")).string(), view.error);
        write_png((fs::path(o_.out) / (stem + "_disparity.png")).string(), view.disparity);
      }
      if (!o_.report.empty()) image.methods.push_back(std::move(view));
    }
    if (!o_.report.empty()) report_.push_back(std::move(image));
    bar_.advance(1, s.id + " EPE" + shown);
  }
  void finish() { bar_.finish(); }
  std::vector<ReportImage>& report() { return report_; }

 private:
  const EvalOptions& o_;
  double maxdisp_;
  std::vector<std::string> names_;
  std::vector<ReportImage> report_;  // with --report: every image's views and metrics
  ProgressBar bar_;
};

// What eval prints and --json writes of a run's scores: one process's, or merged shards'.
void report_scores(const ScoredRun& run, const std::string& json_path) {
  const std::vector<MethodScore>& scores = run.methods;
  const size_t n = scores.empty() ? 0 : scores.front().ids.size();
  std::cout << fmt::format(
      "{} ({} samples{}{}), metrics over 0 < d_gt < {}\n", run.dataset, n,
      run.resize != 1 ? fmt::format(", resized x{}", run.resize) : "",
      run.shards > 1 ? fmt::format(", shard {}/{}", run.shard, run.shards) : "", run.maxdisp);
  nlohmann::ordered_json j;
  for (const MethodScore& m : scores) print_method(m, j);
  if (scores.size() > 1) {
    const MethodScore* best = nullptr;
    for (const MethodScore& m : scores) {
      if (m.name.rfind(method_name(MethodKind::kSgbm), 0) != 0) continue;  // sgbm_wide, ...
      if (!best || m.mean_over_samples().epe < best->mean_over_samples().epe) best = &m;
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
      run.maxdisp, run.maxdisp);
  j["resize"] = run.resize;
  if (run.shards > 1) j["shard"] = fmt::format("{}/{}", run.shard, run.shards);
  if (!json_path.empty()) write_file_atomically(json_path, j.dump(2) + "\n");
}

// --out's files of the scores: per_image.csv (a row per sample and method, in sample order)
// and scores.json (score_file.h), from which eval --merge combines shards.
void write_scores(const std::string& out, const ScoredRun& run) {
  std::string csv = "method,id,pixels,epe,d1,px1,mre,pxre1,bad2,gross\n";
  const size_t n = run.methods.empty() ? 0 : run.methods.front().ids.size();
  for (size_t i = 0; i < n; ++i) {
    for (const MethodScore& m : run.methods) {
      const DisparityMetrics& f = m.per_sample[i];
      csv += fmt::format("{},{},{},{:.4f},{:.3f},{:.3f},{:.4f},{:.3f},{:.3f},{:.3f}\n", m.name,
                         m.ids[i], f.pixels, f.epe, f.d1, f.px1, f.mre, f.pxre1, f.bad2, f.gross);
    }
  }
  fs::create_directories(out);
  write_file_atomically((fs::path(out) / "per_image.csv").string(), csv);
  write_file_atomically((fs::path(out) / "scores.json").string(), scores_json(run));
}

void run_eval(const EvalOptions& o) {
  // Refused now, not after the evaluation.
  for (const std::string* file : {&o.json, &o.report}) {
    if (!file->empty()) output_target(*file);
  }
  if (o.dataset.kind.empty() || o.dataset.root.empty()) {
    throw Error("eval: give --dataset and --root (or --merge with the --out folders of shards)");
  }
  const Shard shard = o.shard.empty() ? Shard{} : parse_shard(o.shard);
  const auto whole = make_dataset(o.dataset);
  evaluated_samples(*whole, o.samples);  // an empty dataset is an error, a shard may be empty
  const DatasetPart part = shard_of(*whole, shard, static_cast<size_t>(o.samples));
  const int64_t n = static_cast<int64_t>(part.size());
  if (n == 0) throw Error(fmt::format("eval --shard {}: this part holds no sample", o.shard));
  // Metrics over 0 < d_gt < maxdisp: the weights' maxdisp, or --maxdisp without a network.
  double maxdisp = static_cast<double>(o.network.config.maxdisp);
  const auto methods = make_methods(o, o.pair_mode || part.test_view(0).binocular, maxdisp);
  EvaluationOptions eo;
  eo.samples = 0;  // the part is of the first --samples already
  eo.pair_mode = o.pair_mode;
  eo.sequence = o.sequence;
  eo.seed_range = o.seed_range;
  const double views = views_ratio(o);
  eo.rig_ratio = views > 0 ? views : o.network.rig_ratio();
  eo.resize = o.resize;
  eo.min_confidence = o.min_confidence;
  eo.hint_density = o.hints == "ground-truth" ? o.hint_density : 0;
  eo.maxdisp = maxdisp;
  SampleWriter writer(o, methods, maxdisp, n);
  ScoredRun run{o.dataset.kind, shard.index, shard.count, maxdisp,
                o.resize,       o.pair_mode, o.sequence,  {}};
  run.methods =
      evaluate(part, methods, eo,
               [&](const Sample& s, const std::vector<SampleResult>& r) { writer(s, r); });
  writer.finish();
  if (!o.out.empty()) write_scores(o.out, run);
  report_scores(run, o.json);
  if (!o.report.empty()) write_report(o.report, run, std::move(writer.report()));
}

// eval --merge DIR...: the scores.json of each shard's --out, as one process over all the
// samples would have scored them.
void run_merge(const EvalOptions& o) {
  if (!o.dataset.kind.empty() || !o.dataset.root.empty() || !o.shard.empty()) {
    throw Error(
        "eval --merge combines the scores and images the shards wrote: give it with --json, "
        "--report and --out only (no --dataset, --root or --shard)");
  }
  for (const std::string* file : {&o.json, &o.report}) {
    if (!file->empty()) output_target(*file);
  }
  std::vector<std::pair<std::string, ScoredRun>> shards;
  for (const std::string& dir : o.merge) {
    const std::string file = (fs::path(dir) / "scores.json").string();
    shards.emplace_back(file,
                        parse_scores(read_text_file(file, "eval's scores", size_t{1} << 30), file));
  }
  const ScoredRun merged = merge_scored_runs(shards);
  std::vector<ReportImage> images;  // read before anything is written: a missing one is an error
  for (size_t k = 0; k < shards.size() && !o.report.empty(); ++k) {
    for (size_t i = 0; i < shards[k].second.methods.front().ids.size(); ++i) {
      images.push_back(written_report_image(o.merge[k], shards[k].second, i));
    }
  }
  if (!o.out.empty()) write_scores(o.out, merged);
  report_scores(merged, o.json);
  if (!o.report.empty()) write_report(o.report, merged, std::move(images));
}

// --dataset, --root, --list and the Middlebury layout: what is read.
void add_eval_data_options(CLI::App& cmd, EvalOptions& o) {
  cmd.add_option("--dataset", o.dataset.kind,
                 "carla | kitti | middlebury | eisats | folder (required, but with --merge)");
  cmd.add_option("--root", o.dataset.root, "data root (required, but with --merge)");
  cmd.add_option("--list", o.dataset.list, "list file (middlebury: optional)");
  cmd.add_option("--middlebury-scale", o.dataset.middlebury_scale,
                 "divisor of Middlebury 8-bit disparities (half size: 2)")
      ->capture_default_str()
      ->check(above(0));
  cmd.add_option("--middlebury-views", o.middlebury_views,
                 "middlebury 2005/2006 sets: the views taken as Left, Middle, Right, e.g. 1,2,5 "
                 "(view1 and two to its right; default 1,3,5): a rig of another baseline ratio "
                 "(here 4), which --ratio is set to");
}

// --json, --out, --report: what is written.
void add_eval_output_options(CLI::App& cmd, EvalOptions& o) {
  cmd.add_option("--json", o.json, "write the metrics (overall, per range, per image) here");
  cmd.add_option("--out", o.out,
                 "folder for per_image.csv, scores.json (what --merge combines), KITTI-style "
                 "error maps, colourised predictions and the Left views (what --merge --report "
                 "shows)");
  cmd.add_option("--merge", o.merge,
                 "the --out folders of the N shards of one evaluation (--shard K/N): print and "
                 "write (--json, --out, --report) the scores and page one process over all the "
                 "samples gives");
  cmd.add_option("--report", o.report,
                 "one self-contained HTML page: per image (worst first) the Left view and each "
                 "method's colourised disparity and error map with its metrics, the summary "
                 "table and the sparsification curves");
}

// Which samples, and how they are fed: --samples, --pair-mode, --sequence (--seed-range), --resize.
void add_eval_sample_options(CLI::App& cmd, EvalOptions& o) {
  cmd.add_option("--samples", o.samples, "evaluate only the first N samples")->check(at_least(1));
  cmd.add_option("--shard", o.shard,
                 "K/N: evaluate only the K-th of N parts of the (first --samples) samples, a "
                 "contiguous block, so that N processes each score one");
  cmd.add_flag("--pair-mode", o.pair_mode,
               "evaluate triples as stereo pairs (L, R; R fed as M, ratio 1): the binocular "
               "deployment, to measure what the middle view adds");
  cmd.add_flag("--sequence", o.sequence,
               "the samples are a sequence's frames in order (synth --sequence): also each "
               "method's flicker, the mean change of its error at a pixel from one frame to the "
               "next");
  add_seed_range_flag(cmd, o.seed_range)->needs("--sequence");
  cmd.add_option("--resize", o.resize,
                 "resize the views and the ground truth (disparities with them) by this factor "
                 "before every method: e.g. 0.5 measures a rig whose disparities are half as "
                 "large")
      ->check(between(kMinRescale, kMaxRescale))
      ->capture_default_str();
}

}  // namespace

void add_eval_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "EPE, D1, px-1, MRE, px-re-1 overall and per depth range on a dataset");
  add_eval_data_options(*cmd, *o);
  o->network.add_to(*cmd, /*weights_required=*/false);
  o->network.add_pair_weights_to(*cmd);
  cmd->add_option(
         "--method", o->methods,
         "net (the network; --weights, default the bundled ones), sgbm (OpenCV "
         "StereoSGBM on the wide pair and on the narrow pair x r), tri-sgm (multi-baseline "
         "SGM on both pairs, and on each pair alone); SGBM and tri-sgm take their range "
         "from the ground truth and fill holes along rows by the background; several methods are "
         "evaluated on the same pixels")
      ->capture_default_str()
      ->check(CLI::IsMember(method_names()));
  add_eval_output_options(*cmd, *o);
  add_eval_sample_options(*cmd, *o);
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
  add_method_options(*cmd, o->matcher, /*per_run=*/false);
  cmd->callback([o, &run] {
    run = [o] {
      apply_middlebury_views(*o);
      if (o->merge.empty()) {
        run_eval(*o);
      } else {
        run_merge(*o);
      }
    };
  });
}

}  // namespace tristereo::app
