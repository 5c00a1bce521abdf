#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "model/tristereo_net.h"

namespace tristereo::app {

// Options every subcommand shares.
struct GlobalOptions {
  int threads = 0;  // 0: all cores
  bool verbose = false;
};

// Options naming a network: its weights, or the config of a fresh one.
struct NetworkOptions {
  std::string weights;
  ModelConfig config;
  bool partial = false;

  void add_to(CLI::App& cmd, bool weights_required);
};

// Builds the network: from --weights when given (its own config wins for our checkpoints),
// else freshly initialised from --variant/--maxdisp/--ratio.
TriStereoNet make_network(const NetworkOptions& options);

// The bundled weights file (data/weights/ of the installation); throws Error when missing.
std::string bundled_weights_path();

// Each subcommand registers itself and sets `run` to what it does when chosen.
void add_profile_command(CLI::App& app, std::function<void()>& run);
void add_export_command(CLI::App& app, std::function<void()>& run);
void add_synth_command(CLI::App& app, std::function<void()>& run);
void add_train_command(CLI::App& app, std::function<void()>& run);
void add_eval_command(CLI::App& app, std::function<void()>& run);
void add_infer_command(CLI::App& app, std::function<void()>& run);
void add_demo_command(CLI::App& app, std::function<void()>& run);
void add_bench_command(CLI::App& app, std::function<void()>& run);

}  // namespace tristereo::app
