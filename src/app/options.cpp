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
#include "infer/predictor_options.h"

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

// Every row of `rows` as --name-with-dashes (a switch: --no-name too), with the row's check and
// error text; `per_run`: the rows eval chooses itself too; the rows' help in `group` where given.
template <class Settings>
void add_setting_options(CLI::App& cmd, Settings& settings,
                         const std::vector<SettingOption<Settings>>& rows, bool per_run,
                         const std::string& group) {
  for (const SettingOption<Settings>& row : rows) {
    if (row.per_run && !per_run) continue;
    const std::string flag = command_line_flag(row.name);
    // The table's check and text; CLI11 reports a ValidationError as it does its own.
    auto set = [&settings, &row, flag](const std::string& text) {
      try {
        row.set(settings, text, flag);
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
                   ->default_str(row.text(settings));
    }
    if (!group.empty() && !row.per_run) option->group(group);
  }
}

}  // namespace

void add_predictor_options(CLI::App& cmd, PredictorSettings& settings, std::string& hints,
                           const std::string& other) {
  add_setting_options(cmd, settings, predictor_options(), true, "");
  cmd.add_option("--hints", hints,
                 "net: sparse disparities that guide the network's cost volumes: none (the "
                 "paper's network), tri-sgm (its pixels of at least --hint-min-confidence: how "
                 "the bundled weights, triple and pair, were trained; auto names it too)" +
                     other)
      ->capture_default_str();
  cmd.add_option("--max-memory", settings.max_memory_mb,
                 "MB a prediction keeps within (default: what the machine has free, or the "
                 "cgroup's limit): a method whose estimated peak exceeds it is refused before it "
                 "allocates, naming the estimate, and the network's upscaling is held to what fits")
      ->check(at_least(0.0));
}

HintSource hint_source(const std::string& hints) {
  return named_hint_source(hints).value_or(HintSource::kSample);
}

PredictorSettings predictor_settings(PredictorSettings settings, const std::string& hints) {
  settings.hints.source = hint_source(hints);
  return settings.loaded();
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
  add_setting_options(cmd, m, method_options(), per_run, "tri-sgm");
}

}  // namespace tristereo::app
