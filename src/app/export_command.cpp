// `tristereo export`: the weights as a state dict or checkpoint, or the inference network as an
// ONNX or TorchScript file that other runtimes run without tristereo (python/tristereo_export.py
// traces the Python reference network, which the parity tests hold equal to ours).

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/output_target.h"
#include "core/process.h"
#include "io/state_dict.h"
#include "model/tristereo_net.h"
#include "train/training_checkpoint.h"

namespace tristereo::app {

namespace {

namespace fs = std::filesystem;

struct ExportOptions {
  NetworkOptions network;
  std::string out;
  std::string format = "state-dict";
  bool half = false;
  bool trained = false;  // a training checkpoint's trained weights, not its average's
  uint64_t seed = 0;
  int64_t height = 0, width = 0;
  std::string mode = "trinocular";
  int opset = 16;
};

bool deployable(const std::string& format) { return format == "onnx" || format == "torchscript"; }

void export_deployable(const ExportOptions& o, TriStereoNetImpl& net) {
  if (o.height < 1 || o.width < 1) {
    throw Error("export --format " + o.format + ": --height and --width (pixels) are required");
  }
  const ScratchDir scratch("tristereo_export_");
  const fs::path weights = fs::path(scratch.path) / "state_dict.pt",
                 log = fs::path(scratch.path) / "python.log",
                 // Python writes beside its log; the file is then written whole to --out.
      graph = fs::path(scratch.path) / ("graph" + fs::path(o.out).extension().string());
  write_state_dict(weights.string(), module_state_dict(net), /*half=*/false);
  const ModelConfig& c = net.config();
  // No shell between us and Python: the paths are arguments as they are.
  const std::vector<std::string> argv = {"/usr/bin/python3",
                                         data_root() + "/python/tristereo_export.py",
                                         "--weights",
                                         weights.string(),
                                         "--variant",
                                         c.variant,
                                         "--maxdisp",
                                         std::to_string(c.maxdisp),
                                         "--ratio",
                                         fmt::format("{}", c.ratio),
                                         "--height",
                                         std::to_string(o.height),
                                         "--width",
                                         std::to_string(o.width),
                                         "--mode",
                                         o.mode,
                                         "--batch-norm",
                                         batch_norm_statistics_name(net.batch_norm_statistics()),
                                         "--format",
                                         o.format,
                                         "--opset",
                                         std::to_string(o.opset),
                                         "--threads",
                                         std::to_string(at::get_num_threads()),
                                         "--out",
                                         graph.string()};
  spdlog::info("tracing the network for {} ({}x{}, {}; about a minute)", o.format, o.height,
               o.width, o.mode);
  const int status = run_process(argv, {log.string(), ""});
  if (status != 0) {
    std::ifstream in(log);
    std::stringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    if (text.size() > 2000) text = "..." + text.substr(text.size() - 2000);
    throw Error("export --format " + o.format + " failed" +
                (status < 0 ? std::string(": /usr/bin/python3 did not start")
                            : std::string(" (needs Debian's python3-torch") +
                                  (o.format == "onnx" ? " and python3-onnx" : "") + ")") +
                ":\n" + text);
  }
  if (!fs::exists(graph)) {
    throw Error("export --format " + o.format + ": Python ended without writing " + o.out);
  }
  const std::vector<uint8_t> bytes = read_file_bytes(graph.string());
  write_file_atomically(o.out, bytes.data(), bytes.size());
}

void run_export(const ExportOptions& o) {
  output_target(o.out);  // refused before the network is built, not after a minute of tracing
  NetworkOptions network = o.network;
  // A pair graph, like infer's stereo pairs, takes the bundled pair weights where they exist.
  if (deployable(o.format) && network.weights.empty() && o.mode == "pair") {
    network.weights = bundled_pair_weights_path();
  }
  if (deployable(o.format) && network.weights.empty() && o.mode == "l-shaped") {
    network.weights = bundled_l_shaped_weights_path();
  }
  if (deployable(o.format) && network.weights.empty()) network.weights = bundled_weights_path();
  if (network.weights.empty()) torch::manual_seed(o.seed);
  if (o.mode != "trinocular" && !deployable(o.format)) {
    throw Error("export --mode " + o.mode + ": only for --format onnx or torchscript");
  }
  TriStereoNet net = make_network(network);
  if (o.trained) {
    if (network.weights.empty()) throw Error("export --trained: give the checkpoint (--weights)");
    load_state_dict(*net, read_trained_weights(network.weights), {}, network.weights);
  }
  if (o.format == "checkpoint") {
    write_checkpoint(o.out, *net, o.half);
  } else if (o.format == "state-dict") {
    write_state_dict(o.out, module_state_dict(*net), o.half);
  } else {
    export_deployable(o, *net);
  }
  const ModelConfig& c = net->config();
  spdlog::info("wrote {} ({}, {}, maxdisp {}, ratio {}{})", o.out, o.format, c.variant, c.maxdisp,
               o.mode == "pair" ? 1.0 : c.ratio,
               deployable(o.format)
                   ? fmt::format(", {}, {}x{}, batch-norm {}", o.mode, o.height, o.width,
                                 batch_norm_statistics_name(net->batch_norm_statistics()))
                   : "");
}

}  // namespace

void add_export_command(CLI::App& app, std::function<void()>& run) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "write the weights (a state dict for torch.load, or a tristereo checkpoint), or the "
      "inference network as ONNX or TorchScript for other runtimes");
  options->network.add_to(*cmd, /*weights_required=*/false);
  cmd->add_option("--out", options->out, "output file (.pt, .onnx)")->required();
  cmd->add_option("--format", options->format,
                  "state-dict (a dict of tensors), checkpoint (weights + config), onnx or "
                  "torchscript (the network, images in [0, 1] to disparity; weights default to "
                  "the bundled ones)")
      ->check(CLI::IsMember({"state-dict", "checkpoint", "onnx", "torchscript"}))
      ->capture_default_str();
  cmd->add_option("--height", options->height, "onnx/torchscript: image height (fixed)")
      ->check(above(0));
  cmd->add_option("--width", options->width, "onnx/torchscript: image width (fixed)")
      ->check(above(0));
  cmd->add_option("--mode", options->mode,
                  "onnx/torchscript: trinocular (inputs left, middle, right), pair (left, "
                  "right; ratio 1; without --weights the bundled pair weights, as infer's pairs) "
                  "or l-shaped (left, top, right: Top above Left, matched along columns; the "
                  "weights' ratio is b_LR / b_LT; without --weights the bundled L-shaped weights)")
      ->check(CLI::IsMember({"trinocular", "pair", "l-shaped"}))
      ->capture_default_str();
  cmd->add_option("--opset", options->opset, "onnx: operator set")
      ->check(between(13, 17))
      ->capture_default_str();
  cmd->add_flag("--fp16", options->half,
                "state-dict/checkpoint: store floating tensors as float16 (half the size; a "
                "tensor with values beyond float16's range stays float32)");
  cmd->add_flag("--trained", options->trained,
                "with a training checkpoint as --weights (best.pt, checkpoint_last.pt): its "
                "trained weights instead of their moving average (a run without "
                "\"weight_average\" has only the trained ones)");
  cmd->add_option("--seed", options->seed,
                  "state-dict/checkpoint without --weights: seed of a freshly initialised network")
      ->capture_default_str();
  cmd->callback([options, &run] { run = [options] { run_export(*options); }; });
}

}  // namespace tristereo::app
