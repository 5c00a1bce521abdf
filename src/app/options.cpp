// The options several commands share, registered the same way everywhere (app/commands.h); no
// LibTorch: the classical front end registers them too.

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "app/commands.h"
#include "core/disparity_range.h"
#include "core/error.h"
#include "core/variant.h"
#include "infer/cost_network_file.h"
#include "infer/method_options.h"
#include "infer/predictor_settings.h"

namespace tristereo::app {

void NetworkOptions::check_ratio_matches(double ratio, const std::string& source) const {
  if (given(ratio_option) && std::abs(config.ratio - ratio) > 1e-6) {
    throw Error(
        fmt::format("--ratio {} contradicts {}, whose ratio is {}", config.ratio, source, ratio));
  }
}

void NetworkOptions::add_to(CLI::App& cmd, bool weights_required) {
  auto* w = cmd.add_option("--weights", weights,
                           "weights: a tristereo checkpoint or a torch.save file (a dict of "
                           "tensors, or one under 'model'/'state_dict'; 'module.' prefixes ok)");
  if (weights_required)
    w->required()->check(CLI::ExistingFile);
  else
    w->check(CLI::ExistingFile);
  std::string variants;
  for (const auto& v : variant_names()) variants += (variants.empty() ? "" : ", ") + v;
  variant_option =
      cmd.add_option("--variant", config.variant,
                     "network variant (weights that name theirs must match): " + variants)
          ->capture_default_str();
  maxdisp_option =
      cmd.add_option("--maxdisp", config.maxdisp,
                     "maximum disparity, wide-baseline pixels, a multiple of 16 " +
                         fmt::format("(default: the weights' own, {0} for the "
                                     "bundled ones; the classical methods {0}; the same "
                                     "weights run any)",
                                     kDefaultMaxdisp))
          ->check(between(16, ModelConfig::kMaxMaxdisp));
  ratio_option = cmd.add_option("--ratio", config.ratio,
                                "baseline ratio r = b_LR / b_LM >= 1 (default: the rig's, else "
                                "the weights' own; the same weights run any)")
                     ->capture_default_str()
                     ->check(between(1, ModelConfig::kMaxRatio));
  cmd.add_option("--batch-norm", batch_norm,
                 "batch-norm statistics at inference: input (each image's own, as the bundled "
                 "weights were trained with batch 1) or running (the weights' running averages)")
      ->check(CLI::IsMember({"input", "running"}))
      ->capture_default_str();
  cmd.add_flag("--partial", partial,
               "load the weights that match and report the rest, instead of refusing");
}

void NetworkOptions::add_pair_weights_to(CLI::App& cmd) {
  cmd.add_option("--pair-weights", pair_weights,
                 "weights that run stereo pairs (R fed as M; 'none': --weights for them too); "
                 "default: the bundled pair weights (data/weights/tristereo_real_pair.pt) when "
                 "--weights is not given, else --weights")
      ->check(CLI::ExistingFile | CLI::IsMember({"none"}));
}

CLI::Option* add_precision_option(CLI::App& cmd, std::string& precision, const std::string& what) {
  return cmd
      .add_option("--precision", precision,
                  "fp32, bf16 (oneDNN autocast, fp32 weights) or auto: bf16 where the CPU has "
                  "native bf16 (AVX512-BF16/AMX), else fp32" +
                      what)
      ->check(CLI::IsMember({"fp32", "bf16", "auto"}));
}

void add_min_confidence_option(CLI::App& cmd, double& min_confidence, const std::string& what) {
  cmd.add_option("--min-confidence", min_confidence, what)->check(between(0.0, 1.0));
}

namespace {

void add_confidence_radius_option(CLI::App& cmd, double& radius) {
  cmd.add_option("--confidence-radius", radius,
                 "net: the confidence is the probability mass within this many px of the "
                 "estimate")
      ->capture_default_str()
      ->check(above(0));
}

void add_refinement_options(CLI::App& cmd, WeightedMedianOptions& o) {
  cmd.add_option("--refine-radius", o.radius,
                 "net: radius (px) of the weighted median, guided by the Left view, that moves the "
                 "disparity's edges to the image's colour edges; 0: the network's output as it is")
      ->capture_default_str()
      ->check(between(0, WeightedMedianOptions::kMaxRadius));
  cmd.add_option("--refine-sigma", o.sigma,
                 "net: colour difference (8-bit levels) at which a neighbour's weight in that "
                 "median falls to e^-1/2")
      ->capture_default_str()
      ->check(between(WeightedMedianOptions::kMinSigma, WeightedMedianOptions::kMaxSigma));
  cmd.add_option("--refine-min-confidence", o.min_confidence,
                 "net: only the pixels of at least this confidence count in that median's "
                 "windows (the others take their values from sure neighbours); 0: all pixels")
      ->capture_default_str()
      ->check(between(0.0, 1.0));
}

void add_estimate_option(CLI::App& cmd, double& radius) {
  cmd.add_option("--estimate-radius", radius,
                 "net: the disparity is the mean of the network's distribution within this many "
                 "px of its most probable disparity (on the stronger side of a depth edge rather "
                 "than between the two); 0: the mean over all disparities, as trained")
      ->capture_default_str()
      ->check(between(0.0, 1024.0));
}

void add_agreement_option(CLI::App& cmd, MatcherAgreement& agreement, VetoModelNames& veto_models) {
  cmd.add_option("--matcher-agreement", agreement.max_difference,
                 "net: where tri-sgm's disparity lies within this many px of the network's, the "
                 "pixel takes tri-sgm's (the network picks the surface, the matching of the "
                 "images the sub-pixel value on it); 0: the network's value everywhere")
      ->capture_default_str()
      ->check(between(0.0, MatcherAgreement::kMaxDifference));
  cmd.add_option("--matcher-trust", agreement.trust_confidence,
                 "net: tri-sgm's pixels of at least this confidence take its value whatever the "
                 "network's (with --matcher-agreement above 0); 0: off")
      ->capture_default_str()
      ->check(between(0.0, 1.0));
  std::map<std::string, MatcherHoles> holes;
  for (const MatcherHoles h : kMatcherHoles) holes[matcher_holes_name(h)] = h;
  cmd.add_option("--matcher-holes", agreement.holes,
                 "net: what tri-sgm's holes take (with --matcher-agreement above 0): background "
                 "(the default: as every method fills them, the farther of the hole's two "
                 "neighbours along the row), bounded (an occlusion, where the right neighbour is "
                 "nearer than the left one by more than the bound, the left one's value; elsewhere "
                 "the network's where it lies within the bound of the two neighbours' values, else "
                 "the left one's) or network (the network's value)")
      ->transform(CLI::CheckedTransformer(holes));
  cmd.add_option("--matcher-veto", agreement.veto_difference,
                 "net: tri-sgm's pixels that the network contradicts by more than this many px, "
                 "where the network's confidence reaches --matcher-veto-confidence and tri-sgm's "
                 "stays below it, become holes (with --matcher-agreement above 0); 0: off")
      ->capture_default_str()
      ->check(between(0.0, MatcherAgreement::kMaxVeto));
  cmd.add_option("--matcher-veto-confidence", agreement.veto_confidence,
                 "net: the confidence of that veto (the network's at least, tri-sgm's below)")
      ->capture_default_str()
      ->check(above(0.0) & between(0.0, 1.0));
  cmd.add_option("--matcher-veto-model", veto_models.triple,
                 "net: the learned veto that decides a triple's pixels instead of that rule "
                 "(with --matcher-agreement above 0): bundled (trained on the bundled network's "
                 "triples), a model file (scripts/train_veto.py) or none (the rule); stereo pairs "
                 "keep the rule, beside --matcher-pair-veto-model")
      ->capture_default_str();
  cmd.add_option("--matcher-pair-veto-model", veto_models.pair,
                 "net: a learned check of a stereo pair's tri-sgm pixels beside --matcher-veto's "
                 "rule (a pixel either drops becomes a hole; with --matcher-agreement above 0): "
                 "none (the rule alone), bundled (on tri-sgm's own evidence, trained on the "
                 "training sets' pairs: better on indoor scenes like them, worse on street "
                 "scenes) or a model file (scripts/train_veto.py MODE=pair)")
      ->capture_default_str();
}

void add_hint_options(CLI::App& cmd, std::string& hints, double& min_confidence,
                      const std::string& other) {
  cmd.add_option("--hints", hints,
                 "net: sparse disparities that guide the network's cost volumes: none (the "
                 "paper's network), tri-sgm (its pixels of at least --hint-min-confidence: how "
                 "the bundled weights, triple and pair, were trained; auto names it too)" +
                     other)
      ->capture_default_str();
  cmd.add_option("--hint-min-confidence", min_confidence,
                 "net with --hints tri-sgm: tri-sgm's pixels of at least this confidence guide")
      ->capture_default_str()
      ->check(between(0.0, 1.0));
}

void add_upscale_option(CLI::App& cmd, double& target) {
  cmd.add_option("--upscale-target", target,
                 "net: where a first estimate's 99th-percentile disparity is below this share of "
                 "maxdisp (by 1.25x or more), the views are upscaled to bring it there (at most "
                 "4x); the estimate is tri-sgm's where the hints or the agreement run it (the "
                 "network then runs once), else the network's own (it then runs again); 0: off")
      ->capture_default_str()
      ->check(between(0.0, 1.0));
}

}  // namespace

void add_predictor_options(CLI::App& cmd, PredictorSettings& settings, std::string& hints,
                           VetoModelNames& veto_models, const std::string& other) {
  add_confidence_radius_option(cmd, settings.confidence_radius);
  add_refinement_options(cmd, settings.refinement);
  add_upscale_option(cmd, settings.upscale_target);
  add_estimate_option(cmd, settings.estimate_radius);
  add_agreement_option(cmd, settings.agreement, veto_models);
  add_hint_options(cmd, hints, settings.hints.min_confidence, other);
  cmd.add_option("--max-memory", settings.max_memory_mb,
                 "MB a prediction keeps within (default: what the machine has free, or the "
                 "cgroup's limit): a method whose estimated peak exceeds it is refused before it "
                 "allocates, naming the estimate, and the network's upscaling is held to what fits")
      ->check(at_least(0.0));
}

HintSource hint_source(const std::string& hints) {
  return named_hint_source(hints).value_or(HintSource::kSample);
}

PredictorSettings predictor_settings(PredictorSettings settings, const std::string& hints,
                                     const VetoModelNames& veto_models) {
  settings.hints.source = hint_source(hints);
  settings.agreement.veto_model = named_veto_model(veto_models.triple);
  settings.agreement.pair_veto_model = named_pair_veto_model(veto_models.pair);
  return settings;
}

CLI::Option* add_seed_range_flag(CLI::App& cmd, bool& seed_range) {
  return cmd.add_flag("--seed-range", seed_range,
                      "sgbm and tri-sgm on a stream: each frame after the first searches 1.2 "
                      "times the 99.5th percentile of the previous frame's disparities plus 8 px "
                      "(rounded up to 16, at least 32, at most --maxdisp) instead of the whole "
                      "range; a scene that comes nearer widens it again");
}

CLI::Option* add_method_option(CLI::App& cmd, MethodKind& method, const std::string& help) {
  return cmd
      .add_option_function<std::string>(
          "--method", [&method](const std::string& name) { method = parse_method(name); }, help)
      ->default_str(method_name(method))
      ->check(CLI::IsMember(method_names()));
}

void add_method_options(CLI::App& cmd, MethodSettings& m, bool per_run) {
  for (const MethodOption& row : method_options()) {
    if (row.per_run && !per_run) continue;
    const std::string flag = command_line_flag(row);
    // The table's check and text; CLI11 reports a ValidationError as it does its own.
    auto set = [&m, &row, flag](const std::string& text) {
      try {
        row.set(m, text, flag);
      } catch (const Error& e) {
        throw CLI::ValidationError(e.what());
      }
    };
    CLI::Option* option = nullptr;
    if (row.type == OptionType::kSwitch) {
      option = cmd.add_flag_function(
          flag + ",!--no-" + flag.substr(2), [set](int64_t n) { set(switch_text(n > 0)); },
          row.help);
      option->disable_flag_override();  // --fill=maybe: an error, not a conversion's exception
    } else {
      static const std::map<OptionType, const char*> kTypeNames = {{OptionType::kInteger, "INT"},
                                                                   {OptionType::kReal, "FLOAT"},
                                                                   {OptionType::kName, "NAME"},
                                                                   {OptionType::kFile, "FILE"}};
      option = cmd.add_option_function<std::string>(flag, set, row.help + " (" + row.takes + ")")
                   ->type_name(kTypeNames.at(row.type))
                   ->default_str(row.text(m));
    }
    if (!row.per_run) option->group("tri-sgm");
  }
}

}  // namespace tristereo::app
