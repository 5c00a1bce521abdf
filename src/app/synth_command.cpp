// `tristereo synth`: render a synthetic trinocular dataset in the CARLA layout.

#include <spdlog/spdlog.h>

#include <chrono>

#include "app/commands.h"
#include "core/clock.h"
#include "data/disparity_io.h"
#include "data/image_io.h"
#include "data/synthetic/generator.h"
#include "infer/color_map.h"

namespace tristereo::app {

namespace {

struct SynthCommandOptions {
  SynthOptions synth;
  std::string out;
  int64_t count = 0;
  bool preview = true;
};

// preview.png: the first sample's three views and its colourised disparity, stacked.
void write_preview(const std::string& out, RigLayout layout) {
  const std::string dir = out + "/";
  std::vector<cv::Mat> rows;
  for (const char* view : {"Left", layout == RigLayout::kLShaped ? "Top" : "Middle", "Right"}) {
    rows.push_back(read_image(dir + view + "/000000.png"));
  }
  const DisparityMap d = read_disparity(dir + "Disparity/000000.pfm");
  cv::Mat colour;
  colorize_disparity_with_legend(d).convertTo(colour, CV_32FC3, 1.0 / 255);
  rows.push_back(colour);
  cv::Mat stacked;
  cv::vconcat(rows, stacked);
  write_png(dir + "preview.png", stacked);
}

void run_synth(SynthCommandOptions o, int threads) {
  o.synth.threads = threads;
  const auto start = std::chrono::steady_clock::now();
  write_synthetic_dataset(o.synth, o.out, o.count);
  if (o.preview) write_preview(o.out, o.synth.layout);
  const double s = seconds_since(start);
  const RigGeometry rig = o.synth.rig();
  spdlog::info(
      "wrote {} samples ({}x{}) to {} in {:.1f} s ({:.2f} samples/s); focal {:.1f} px, "
      "b_LR {} m, r {} ({}); lists train.txt/test.txt, rig.json",
      o.count, o.synth.width, o.synth.height, o.out, s, o.count / s, rig.focal_px, rig.baseline_lr,
      rig.ratio(), rig_layout_name(rig.layout));
}

}  // namespace

void add_synth_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<SynthCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synth",
      "render synthetic trinocular driving scenes with exact ground truth (CARLA layout: Left/ "
      "Middle/ Right/ Disparity/ Occlusion/, train.txt, test.txt, rig.json)");
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_option("--count", o->count, "number of samples")->required()->check(above(0));
  cmd->add_option("--height", o->synth.height, "image height")
      ->capture_default_str()
      ->check(between(16, 8192));
  cmd->add_option("--width", o->synth.width, "image width")
      ->capture_default_str()
      ->check(between(16, 8192));
  cmd->add_option("--seed", o->synth.seed, "random seed (same seed: byte-identical files)")
      ->capture_default_str();
  cmd->add_option("--family", o->synth.family,
                  "scenes: street, objects (shapes in front of a wall), room (interiors), shelves "
                  "(horizontal structure: shelving, railings, blinds), mixed (street, objects "
                  "or room) or all (the four)")
      ->capture_default_str();
  cmd->add_option_function<std::string>(
         "--layout", [o](const std::string& name) { o->synth.layout = parse_rig_layout(name); },
         "inline (Left, Middle, Right on one row) or l-shaped (Top above Left, Right to its "
         "right; writes Top/ in Middle/'s place)")
      ->default_str("inline");
  cmd->add_option("--ratio", o->synth.ratio,
                  "baseline ratio r = b_LR / b_LM (in line, >= 1) or b_LR / b_LT (l-shaped, any)")
      ->capture_default_str()
      ->check(between(1.0 / ModelConfig::kMaxRatio, ModelConfig::kMaxRatio));
  cmd->add_option("--baseline", o->synth.baseline, "Left-Right baseline b_LR in metres")
      ->capture_default_str()
      ->check(above(0));
  cmd->add_option("--focal", o->synth.focal, "focal length in pixels (default: from --fov)")
      ->check(above(0));
  cmd->add_option("--fov", o->synth.fov_degrees, "horizontal field of view in degrees")
      ->capture_default_str()
      ->check(between(1, 179));
  cmd->add_option("--supersample", o->synth.supersample, "s x s rays per edge pixel")
      ->capture_default_str()
      ->check(between(1, 16));
  cmd->add_option("--noise", o->synth.noise_sigma, "sensor noise sigma on [0, 1] values")
      ->capture_default_str()
      ->check(between(0, 1));
  cmd->add_option("--split", o->synth.split, "fraction of samples listed in train.txt")
      ->capture_default_str()
      ->check(between(0, 1));
  CLI::Option* sequence =
      cmd->add_flag("--sequence", o->synth.sequence,
                    "one scene seen frame after frame: every sample the first one's scene, the "
                    "rig moved --step metres forward a frame (a drive; the frames' order is the "
                    "files' order)");
  cmd->add_option("--step", o->synth.step,
                  "with --sequence: metres the rig moves forward a frame (0: standing still, "
                  "only the sensor noise changes)")
      ->capture_default_str()
      ->check(between(0, 10))
      ->needs(sequence);
  cmd->add_flag("!--no-preview", o->preview,
                "do not write preview.png (first sample: L, M, R and colourised disparity)");
  cmd->callback([o, &run, &app] {
    const int threads = app.get_option("--threads")->as<int>();
    run = [o, threads] { run_synth(*o, threads); };
  });
}

}  // namespace tristereo::app
