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
#include "infer/network_loading.h"
#include "infer/predictor.h"
#include "io/state_dict.h"
#include "model/tristereo_net.h"

namespace tristereo::app {

TriStereoNet make_network(const NetworkOptions& options) {
  NetworkLoad load;
  load.weights = options.weights;
  load.fresh = options.config;
  if (options.given(options.variant_option)) load.variant = options.config.variant;
  if (options.given(options.maxdisp_option)) load.maxdisp = options.config.maxdisp;
  if (options.given(options.ratio_option)) load.ratio = options.config.ratio;
  load.partial = options.partial;
  load.statistics = parse_batch_norm_statistics(options.batch_norm);
  LoadReport report;
  ModelConfig trained;
  TriStereoNet net = load_inference_network(load, &report, &trained);
  if (options.weights.empty()) return net;
  if (options.partial || !report.complete()) {
    spdlog::info("{}: {}", options.weights, report.summary());
  } else {
    spdlog::debug("{}: {}", options.weights, report.summary());
  }
  if (load.maxdisp > 0 && trained.maxdisp != load.maxdisp) {
    spdlog::info("{}: trained at maxdisp {}, run at --maxdisp {}", options.weights, trained.maxdisp,
                 load.maxdisp);
  }
  return net;
}

DeploymentNetworks deployment_networks_of(const NetworkOptions& options) {
  return deployment_networks(options.weights, options.pair_weights,
                             [options](const std::string& path, const char* deployment) {
                               spdlog::info("{}: {}", deployment, path);
                               NetworkOptions n = options;
                               n.weights = path;
                               return make_network(n);
                             });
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
