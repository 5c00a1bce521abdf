#include "infer/predictor_options.h"

namespace tristereo {
namespace {

using Settings = PredictorSettings;

// A veto model's name: none, bundled or a file (read when the settings are loaded()).
PredictorOption model_file(std::string name, std::string Settings::*field, std::string help) {
  return file_setting<Settings>(
      std::move(name), "none, bundled or a file", std::move(help),
      [field](Settings& s, const std::string& v) { s.*field = v; },
      [field](const Settings& s) { return s.*field; });
}

std::vector<PredictorOption> make_rows() {
  std::vector<PredictorOption> rows;
  auto number = [&rows](std::string name, auto field, NumberBounds b, std::string help) {
    rows.push_back(number_setting<Settings>(std::move(name), field, b, std::move(help)));
  };
  number(
      "confidence_radius", [](auto& s) -> auto& { return s.confidence_radius; },
      {0, 1024, false, false, true},
      "net: the confidence is the probability mass within this many px of the estimate");
  number(
      "refine_radius", [](auto& s) -> auto& { return s.refinement.radius; },
      {0, WeightedMedianOptions::kMaxRadius},
      "net: radius (px) of the weighted median, guided by the Left view, that moves the "
      "disparity's edges to the image's colour edges; 0: the network's output as it is");
  number(
      "refine_sigma", [](auto& s) -> auto& { return s.refinement.sigma; },
      {WeightedMedianOptions::kMinSigma, WeightedMedianOptions::kMaxSigma},
      "net: colour difference (8-bit levels) at which a neighbour's weight in that median "
      "falls to e^-1/2");
  number(
      "refine_min_confidence", [](auto& s) -> auto& { return s.refinement.min_confidence; }, {0, 1},
      "net: only the pixels of at least this confidence count in that median's windows (the "
      "others take their values from sure neighbours); 0: all pixels");
  number(
      "upscale_target", [](auto& s) -> auto& { return s.upscale_target; }, {0, 1},
      "net: where a first estimate's 99th-percentile disparity is below this share of maxdisp "
      "(by 1.25x or more), the views are upscaled to bring it there (at most 4x); the estimate "
      "is tri-sgm's where the hints or the agreement run it (the network then runs once), "
      "else the network's own (it then runs again); 0: off");
  number(
      "estimate_radius", [](auto& s) -> auto& { return s.estimate_radius; }, {0, 1024},
      "net: the disparity is the mean of the network's distribution within this many px of "
      "its most probable disparity (on the stronger side of a depth edge rather than between "
      "the two); 0: the mean over all disparities, as trained");
  number(
      "matcher_agreement", [](auto& s) -> auto& { return s.agreement.max_difference; },
      {0, MatcherAgreement::kMaxDifference},
      "net: where tri-sgm's disparity lies within this many px of the network's, the pixel "
      "takes tri-sgm's (the network picks the surface, the matching of the images the "
      "sub-pixel value on it); 0: the network's value everywhere");
  number(
      "matcher_trust", [](auto& s) -> auto& { return s.agreement.trust_confidence; }, {0, 1},
      "net: tri-sgm's pixels of at least this confidence take its value whatever the "
      "network's (with the matcher agreement above 0); 0: off");
  std::vector<std::string> holes;
  for (const MatcherHoles h : kMatcherHoles) holes.push_back(matcher_holes_name(h));
  rows.push_back(choice_setting<Settings>(
      "matcher_holes", holes,
      "net: what tri-sgm's holes take (with the matcher agreement above 0): background (the "
      "default: as every method fills them, the farther of the hole's two neighbours along the "
      "row), bounded (an occlusion, where the right neighbour is nearer than the left one by "
      "more than the bound, the left one's value; elsewhere the network's where it lies within "
      "the bound of the two neighbours' values, else the left one's) or network (the network's "
      "value)",
      false, [](Settings& s, const std::string& v) { s.agreement.holes = parse_matcher_holes(v); },
      [](const Settings& s) { return matcher_holes_name(s.agreement.holes); }));
  number(
      "matcher_veto", [](auto& s) -> auto& { return s.agreement.veto_difference; },
      {0, MatcherAgreement::kMaxVeto},
      "net: tri-sgm's pixels that the network contradicts by more than this many px, where "
      "the network's confidence reaches the veto's confidence and tri-sgm's stays below it, "
      "become holes (with the matcher agreement above 0); 0: off");
  number(
      "matcher_veto_confidence", [](auto& s) -> auto& { return s.agreement.veto_confidence; },
      {0, 1, false, false, true},
      "net: the confidence of that veto (the network's at least, tri-sgm's below)");
  rows.push_back(model_file(
      "matcher_veto_model", &Settings::veto_model,
      "net: the learned veto that decides a triple's pixels instead of that rule (with the "
      "matcher agreement above 0): bundled (trained on the bundled network's triples), a model "
      "file (scripts/train_veto.py) or none (the rule); stereo pairs keep the rule, beside "
      "the pair veto model"));
  rows.push_back(model_file(
      "matcher_pair_veto_model", &Settings::pair_veto_model,
      "net: a learned check of a stereo pair's tri-sgm pixels beside the veto's rule (a "
      "pixel either drops becomes a hole; with the matcher agreement above 0): none (the rule "
      "alone), bundled (on tri-sgm's own evidence, trained on the training sets' pairs: better "
      "on indoor scenes like them, worse on street scenes) or a model file (scripts/train_veto.py "
      "MODE=pair)"));
  number(
      "hint_min_confidence", [](auto& s) -> auto& { return s.hints.min_confidence; }, {0, 1},
      "net with the hints from tri-sgm: tri-sgm's pixels of at least this confidence guide");
  return rows;
}

}  // namespace

const std::vector<PredictorOption>& predictor_options() {
  static const std::vector<PredictorOption> rows = make_rows();
  return rows;
}

PredictorSettings front_end_predictor_settings() {
  PredictorSettings s;
  s.hints.source = parse_hint_source(kDefaultHints);
  return s;
}

}  // namespace tristereo
