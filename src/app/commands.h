#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "app/data_root.h"
#include "app/option_checks.h"
#include "classical/tri_sgm.h"
#include "classical/weighted_median.h"
#include "infer/guide_hints.h"
#include "infer/matcher_agreement.h"
#include "model/tristereo_net.h"

namespace tristereo {
class Predictor;
}  // namespace tristereo

namespace tristereo::app {

// Options every subcommand shares.
struct GlobalOptions {
  int threads = 0;  // 0: all cores
  // More threads than this is a typing error: each one slows the next on any CPU sold today.
  static constexpr int kMaxThreads = 256;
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

  // --pair-weights (eval, infer): what runs stereo pairs (pair_weights_for in data_root.h).
  std::string pair_weights;

  void add_to(CLI::App& cmd, bool weights_required);
  void add_pair_weights_to(CLI::App& cmd);
  bool given(const CLI::Option* option) const { return option && option->count() > 0; }
};

// Builds the network: from --weights when given (the file's own config, with --maxdisp and
// --ratio overriding it when named: the weights serve any range and ratio; a --variant other
// than the file's is an error), else freshly initialised from --variant/--maxdisp/--ratio.
TriStereoNet make_network(const NetworkOptions& options);

// The predictor's pair network where pair_weights_for(options) names one: make_network with
// those weights and the same overrides. `options` as the command line gave them (before the
// bundled weights fill an empty --weights).
void add_pair_network(Predictor& predictor, const NetworkOptions& options);

// --precision fp32|bf16|auto (checked as it is read), `what` completing its help text.
CLI::Option* add_precision_option(CLI::App& cmd, std::string& precision, const std::string& what);

// --min-confidence C (in [0, 1], `what` its help) and --confidence-radius R (> 0).
void add_confidence_options(CLI::App& cmd, double& min_confidence, double& radius,
                            const std::string& what);

// The network's edge refinement: --refine-radius R (0: off), --refine-sigma S and
// --refine-min-confidence C (defaults those of WeightedMedianOptions; checked where the
// predictor takes them).
void add_refinement_options(CLI::App& cmd, WeightedMedianOptions& options);
// The upscaling of views with small disparities: --upscale-target T
// (Predictor::set_upscale_target).
void add_upscale_option(CLI::App& cmd, double& target);
// The network's estimate: --estimate-radius R (Predictor::set_estimate_radius).
void add_estimate_option(CLI::App& cmd, double& radius);
// tri-sgm's values where they agree with the network's: --matcher-agreement PX
// (Predictor::set_matcher_agreement).
void add_agreement_option(CLI::App& cmd, MatcherAgreement& agreement);

// The network's guiding hints: --hints none|tri-sgm|`other` (its help text's end) and
// --hint-min-confidence C (HintOptions).
void add_hint_options(CLI::App& cmd, std::string& hints, double& min_confidence,
                      const std::string& other);
// --hints as the predictor takes it: a value other than none and tri-sgm names the sample's own
// hints (a file, or eval's ground-truth sample).
HintOptions hint_options(const std::string& hints, double min_confidence);

// tri-sgm's tunable settings: --tri-sgm-p1, --tri-sgm-p2, --intensity-weight, --intensity-cap,
// --gradient-weight, --gradient-cap
// (defaults those of TriSgmOptions; checked by TriSgmOptions::validate where the matcher is made).
void add_tri_sgm_options(CLI::App& cmd, TriSgmOptions& options);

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
