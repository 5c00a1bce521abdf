#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "app/option_checks.h"
#include "classical/tri_sgm.h"
#include "classical/weighted_median.h"
#include "infer/bundled_data.h"
#include "infer/disparity_method.h"
#include "infer/guide_hints.h"
#include "infer/matcher_agreement.h"
#include "infer/method_registry.h"
#include "model/model_config.h"

namespace tristereo {
class Predictor;
struct DeploymentNetworks;
struct PredictorSettings;
class TriStereoNet;  // model/tristereo_net.h: the commands that build one include it
}  // namespace tristereo

namespace tristereo::app {

// How every log line reads: "info: …", the level coloured on a terminal.
inline constexpr const char* kLogPattern = "%^%l%$: %v";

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
  std::string batch_norm = "input";  // --batch-norm: where predict's batch norms take statistics
  // Whether the command line named them (then they override what the weights file says).
  CLI::Option* variant_option = nullptr;
  CLI::Option* maxdisp_option = nullptr;
  CLI::Option* ratio_option = nullptr;

  // --pair-weights (eval, infer): what runs stereo pairs (pair_weights_for in
  // infer/bundled_data.h).
  std::string pair_weights;

  void add_to(CLI::App& cmd, bool weights_required);
  void add_pair_weights_to(CLI::App& cmd);
  bool given(const CLI::Option* option) const { return option && option->count() > 0; }
  // A --ratio named on the command line must be `ratio`, the rig's that `source` gives (a rig
  // file, a calibration, eval's views): an Error naming both otherwise.
  void check_ratio_matches(double ratio, const std::string& source) const;
  // The rig ratio --ratio gives the samples (Sample::rig_ratio), 0 where it is not named.
  double rig_ratio() const { return given(ratio_option) ? config.ratio : 0; }
};

// Builds the network: from --weights when given (the file's own config, with --maxdisp and
// --ratio overriding it when named: the weights serve any range and ratio; a --variant other
// than the file's is an error), else freshly initialised from --variant/--maxdisp/--ratio.
TriStereoNet make_network(const NetworkOptions& options);

// A predictor's pair network where pair_weights_for(options) names one, and its L-shaped network
// where l_shaped_weights_for does (infer/network_loading.h, deployment_networks): make_network
// with those weights and the same overrides. `options` as the command line gave them (before the
// bundled weights fill an empty --weights).
DeploymentNetworks deployment_networks_of(const NetworkOptions& options);

// --precision fp32|bf16|auto (checked as it is read), `what` completing its help text.
CLI::Option* add_precision_option(CLI::App& cmd, std::string& precision, const std::string& what);

// --method NAME, one of the registry's (infer/method_registry.h), read into `method`.
CLI::Option* add_method_option(CLI::App& cmd, MethodKind& method, const std::string& help);

// --min-confidence C (in [0, 1], `what` its help).
void add_min_confidence_option(CLI::App& cmd, double& min_confidence, const std::string& what);

// Every setting of infer/predictor_options.h's table as --name-with-dashes, with the table's
// checks, into `settings` (its values the defaults shown); then --hints none|tri-sgm|`other`
// (its help text's end; the source is set from the name by predictor_settings) and --max-memory
// (which infer's classical matchers keep within too).
void add_predictor_options(CLI::App& cmd, PredictorSettings& settings, std::string& hints,
                           const std::string& other);
// What --hints names: none, tri-sgm, or (any other value) the sample's own hints (a file, or
// eval's ground-truth sample).
HintSource hint_source(const std::string& hints);
// The settings as the command line gave them, with the hint source --hints names, loaded (the
// veto models read: an Error naming a bad file).
PredictorSettings predictor_settings(PredictorSettings settings, const std::string& hints);

// The classical methods' settings of infer/method_options.h's table, each --name-with-dashes
// (a switch: --no-name too), with the table's checks, into `m` (its values the defaults shown);
// `per_run`: views, fill and the SGBM pair too (eval chooses those itself).
void add_method_options(CLI::App& cmd, MethodSettings& m, bool per_run);
// --seed-range: a stream's classical searches after its first frame over the range the previous
// frame needed (StreamRangeSeed).
CLI::Option* add_seed_range_flag(CLI::App& cmd, bool& seed_range);

// Each subcommand registers itself and sets `run` to what it does when chosen.
void add_profile_command(CLI::App& app, std::function<void()>& run);
void add_export_command(CLI::App& app, std::function<void()>& run);
void add_synth_command(CLI::App& app, std::function<void()>& run);
void add_train_command(CLI::App& app, std::function<void()>& run);
void add_eval_command(CLI::App& app, std::function<void()>& run);
void add_infer_command(CLI::App& app, std::function<void()>& run);
void add_demo_command(CLI::App& app, std::function<void()>& run);
void add_bench_command(CLI::App& app, std::function<void()>& run);
void add_calibrate_command(CLI::App& app, std::function<void()>& run);
void add_rectify_command(CLI::App& app, std::function<void()>& run);

}  // namespace tristereo::app
