// The full tool's command line (docs/design.md §7): every command. The `tristereo` executable
// a user runs is the classical front end (app/front_main.cpp), which hands it what needs LibTorch.

#include <spdlog/spdlog.h>

#include <iostream>
#include <thread>

#include <filesystem>

#include "app/command_line.h"
#include "app/commands.h"
#include "app/version.h"
#include "core/allocator.h"
#include "core/disparity_range.h"
#include "core/error.h"
#include "core/threads.h"
#include "core/variant.h"
#include "infer/predictor.h"
#include "io/state_dict.h"
#include "model/tristereo_net.h"

namespace tristereo::app {

namespace {

TriStereoNet load_named_network(const NetworkOptions& options) {
  if (options.weights.empty()) {
    TriStereoNet fresh(options.config);
    fresh->eval();  // as load_network's: for inference
    return fresh;
  }
  LoadReport report;
  TriStereoNet net =
      load_network(options.weights, options.config, LoadOptions{options.partial}, &report);
  if (options.partial || !report.complete()) {
    spdlog::info("{}: {}", options.weights, report.summary());
  } else {
    spdlog::debug("{}: {}", options.weights, report.summary());
  }
  const ModelConfig own = net->config();
  if (options.given(options.variant_option) && options.config.variant != own.variant) {
    throw Error(options.weights + " holds a '" + own.variant + "' network, not --variant '" +
                options.config.variant + "'");
  }
  if (options.given(options.maxdisp_option) && options.config.maxdisp != own.maxdisp) {
    net->set_maxdisp(options.config.maxdisp);
    spdlog::info("{}: trained at maxdisp {}, run at --maxdisp {}", options.weights, own.maxdisp,
                 options.config.maxdisp);
  }
  if (options.given(options.ratio_option) && options.config.ratio != own.ratio) {
    // The ratio calls without a rig run at (and a checkpoint written from it records): a
    // network of that configuration, built with it, holding the file's weights.
    ModelConfig c = net->config();
    c.ratio = options.config.ratio;
    TriStereoNet configured(c);
    load_state_dict(*configured, module_state_dict(*net), {}, options.weights);
    configured->eval();
    return configured;
  }
  return net;
}

}  // namespace

TriStereoNet make_network(const NetworkOptions& options) {
  TriStereoNet net = load_named_network(options);
  net->set_batch_norm_statistics(parse_batch_norm_statistics(options.batch_norm));
  return net;
}

void add_deployment_networks(Predictor& predictor, const NetworkOptions& options) {
  NetworkOptions pair = options, l_shaped = options;
  pair.weights = pair_weights_for(options.weights, options.pair_weights);
  if (!pair.weights.empty()) {
    spdlog::info("stereo pairs: {}", pair.weights);
    predictor.set_pair_network_loader([pair] { return make_network(pair); });
  }
  l_shaped.weights = l_shaped_weights_for(options.weights);
  if (!l_shaped.weights.empty()) {
    predictor.set_l_shaped_network_loader([l_shaped] {
      spdlog::info("L-shaped rigs: {}", l_shaped.weights);
      return make_network(l_shaped);
    });
  }
}

}  // namespace tristereo::app

int main(int argc, char** argv) {
  using namespace tristereo;
  keep_freed_memory_for_reuse();
  app::CommandLine line;
  line.app.set_version_flag("--version", app::version_text);  // computed only when asked
  // In the order a user meets them: --help lists them so.
  app::add_demo_command(line.app, line.run);
  app::add_infer_command(line.app, line.run);
  app::add_eval_command(line.app, line.run);
  app::add_calibrate_command(line.app, line.run);
  app::add_rectify_command(line.app, line.run);
  app::add_train_command(line.app, line.run);
  app::add_synth_command(line.app, line.run);
  app::add_bench_command(line.app, line.run);
  app::add_profile_command(line.app, line.run);
  app::add_export_command(line.app, line.run);
  if (const std::optional<int> status = app::parse_command_line(line, argc, argv)) {
    app::exit_now(*status);
  }
  at::set_num_threads(tool_threads());
  app::exit_now(app::run_command([&] {
    try {
      line.run();
    } catch (const c10::Error& e) {  // LibTorch's message without its C++ backtrace
      throw Error(e.what_without_backtrace());
    }
  }));
}
