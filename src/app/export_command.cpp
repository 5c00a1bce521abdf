// `tristereo export`: weights as a plain dict of tensors for Python's torch.load.

#include <spdlog/spdlog.h>

#include "app/commands.h"
#include "model/state_dict.h"

namespace tristereo::app {

namespace {

struct ExportOptions {
  NetworkOptions network;
  std::string out;
  bool checkpoint = false;
  bool half = false;
  uint64_t seed = 0;
};

void run_export(const ExportOptions& o) {
  if (o.network.weights.empty()) torch::manual_seed(o.seed);
  TriStereoNet net = make_network(o.network);
  if (o.checkpoint) {
    write_checkpoint(o.out, *net, o.half);
  } else {
    write_state_dict(o.out, module_state_dict(*net), o.half);
  }
  spdlog::info("wrote {} ({} {})", o.out, net->config().variant,
               o.checkpoint ? "tristereo checkpoint" : "state dict");
}

}  // namespace

void add_export_command(CLI::App& app, std::function<void()>& run) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "write the weights as a PyTorch-loadable state dict (torch.load gives a dict of tensors)");
  options->network.add_to(*cmd, /*weights_required=*/false);
  cmd->add_option("--out", options->out, "output file (.pt)")->required();
  cmd->add_flag("--checkpoint", options->checkpoint,
                "write a tristereo checkpoint (weights + config) instead of a plain state dict");
  cmd->add_flag("--fp16", options->half, "store floating tensors as float16 (half the size)");
  cmd->add_option("--seed", options->seed,
                  "without --weights: seed of the freshly initialised network")
      ->capture_default_str();
  cmd->callback([options, &run] { run = [options] { run_export(*options); }; });
}

}  // namespace tristereo::app
