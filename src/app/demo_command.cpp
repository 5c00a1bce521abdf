// `tristereo demo`: the main job, the default method on the bundled samples with their metrics.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "app/commands.h"
#include "app/infer_options.h"
#include "core/clock.h"
#include "data/datasets.h"
#include "data/image_io.h"
#include "infer/bundled_data.h"
#include "infer/cost_network_file.h"

namespace fs = std::filesystem;

namespace tristereo::app {

namespace {

struct DemoOptions {
  std::string out = "demo_output";
  std::string precision = "auto";
};

void run_demo(const DemoOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  InferOptions io;
  io.precision = o.precision;
  io.run.verbose = true;
  const RunOptions run = run_options(io);
  const std::string synth_dir = data_root() + "/data/demo/synthetic";
  const RigGeometry synth_rig = read_rig(synth_dir + "/rig.json");
  const std::unique_ptr<DisparityMethod> method = make_method(io);
  spdlog::info("method {} (cost {}, maxdisp {}; learned cost {})", method->label(),
               tri_sgm_cost_name(io.method.tri_sgm.cost), method->maxdisp(),
               bundled_cost_network_path());
  auto run_sample = [&](const Sample& s, const std::string& name, const RigGeometry* rig,
                        const DisparityMap& gt) {
    const std::string dir = (fs::path(o.out) / name).string();
    write_scored(predict_sample(*method, s, dir, rig, run), *method, rig, run, &gt,
                 "the ground truth");
  };

  Sample synth;
  synth.id = "synthetic";
  synth.left = read_image(synth_dir + "/left.png");
  synth.middle = read_image(synth_dir + "/middle.png");
  synth.right = read_image(synth_dir + "/right.png");
  run_sample(synth, "synthetic", &synth_rig, read_disparity(synth_dir + "/disparity.pfm"));

  // Middlebury 2005 Art, half size: L view1, M view3, R view5, d_LR = disp1 / 2.
  const auto mb = make_middlebury_dataset(data_root() + "/data/samples/middlebury2005", "", 2.0);
  const Sample art = mb->get(0);
  run_sample(art, "middlebury_art", nullptr, art.disparity);
  std::cout << fmt::format(
      "demo outputs in {}/synthetic (disparity, colour map, error map, depth, point cloud) and "
      "{}/middlebury_art; {:.1f} s in all\n",
      o.out, o.out, seconds_since(start));
}

}  // namespace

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
