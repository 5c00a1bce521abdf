#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "classical/tri_sgm.h"
#include "data/sample.h"
#include "infer/veto_model.h"

namespace tristereo {

// What tri-sgm's holes (no kept value) take in the agreement step.
enum class MatcherHoles {
  kNetwork,  // the network's value
  // Bounded by the hole's neighbours along the row, its nearest kept values to the left (l) and
  // right (r): where r > l + the bound, an occlusion (the background left of a nearer surface,
  // which the Right view does not see), l; elsewhere the network's value where it lies within
  // the bound of [min(l, r), max(l, r)], else l; a row's start, which the Right view does not
  // see, r. The network then shapes a hole between the surfaces around it but paints no surface
  // there that neither side has. (Against kNetwork on the validation sets, EPE / D1 %: triples
  // 1.005 / 3.81 against 1.169 / 5.10, pairs 1.551 / 7.14 against 2.207 / 10.62.)
  kBounded,
  // The background's, as every method fills its holes (fill_holes_with_background: the farther
  // of l and r); a row without kept values the network's. Better than kBounded on the validation
  // and the training sets, triples and pairs: the network's value in tri-sgm's holes was worse
  // than the background's at every confidence (docs/training.md, "The network as tri-sgm's
  // check").
  kBackground,
};
// Every rule, for the command line's and Python's lists of names.
inline constexpr MatcherHoles kMatcherHoles[] = {MatcherHoles::kNetwork, MatcherHoles::kBounded,
                                                 MatcherHoles::kBackground};
// The rule matcher_holes_name gives `name` (network | bounded | background); Error otherwise.
MatcherHoles parse_matcher_holes(const std::string& name);
std::string matcher_holes_name(MatcherHoles holes);

// The network decides which surface a pixel lies on, the matching of the images where on it:
// wherever tri-sgm's disparity (valid, unfilled) lies within `max_difference` px of the
// network's, the pixel takes tri-sgm's value. The network's sub-pixel errors are its weakness on
// real images (a quarter-resolution cost volume: its errors below 1 px average 0.35 px on
// Tsukuba, tri-sgm's 0.19, docs/training.md). Where the matcher has no value (holes, occlusions,
// untextured walls) `holes` decides.
struct MatcherAgreement {
  // Wide-scale px; 0: off. 1 px keeps the network's every decision above the sub-pixel level
  // (on the 13 training sets: EPE 1.132 -> 1.074 px, D1 5.90 -> 5.92 %; wider bounds lower the
  // EPE further but let the matcher overrule the network, docs/training.md).
  double max_difference = 1.0;
  static constexpr double kMaxDifference = 16.0;
  // tri-sgm's pixels of at least this confidence take its value whatever the network's (0: off):
  // where the matcher kept a pixel (its left-right check, its filters), the matching of the
  // images outranks the network, which then decides only tri-sgm's holes. On the four validation
  // sets (eval --method net --matcher-trust C, mean over images, EPE / D1 %) every lower
  // threshold was better: 1.225 / 5.66 at 0.3, 1.173 / 5.12 at 0.01 (pair mode 2.253 / 11.17 and
  // 2.209 / 10.65); on the 13 training sets, which the network was trained on, 0.3 had the lowest
  // EPE (docs/training.md, "A learned last stage"). 0.01 takes nearly every pixel tri-sgm keeps.
  double trust_confidence = 0.01;
  MatcherHoles holes = MatcherHoles::kBackground;
  // The network's check on tri-sgm: where the network's confidence reaches `veto_confidence`,
  // tri-sgm's stays below it and the two differ by more than `veto_difference` px, tri-sgm's
  // value is dropped before the rest of the step, a hole like its own. On the validation sets
  // (with kBackground holes, triples / pairs, EPE): 0.968 / 1.505 px without it, 0.930 / 1.404
  // with 12 px and 0.5; the same on the training sets 1.208 / 1.694 and 1.059 / 1.603, a plateau
  // from 8 to 16 px and 0.3 to 0.5 (docs/training.md, "The network as tri-sgm's check"). Where
  // the matcher is unsure and the network sure of another surface, the matcher is more often
  // wrong; the network's own value there is worse than the background's all the same.
  double veto_difference = 12.0;  // wide-scale px; 0: off
  double veto_confidence = 0.5;
  static constexpr double kMaxVeto = 1024.0;
  // Where set, the learned veto decides a triple's pixels instead of the hand rule above
  // (veto_model.h; the command line and Python load the bundled model by default); a stereo
  // pair keeps the hand rule (agreement_for).
  std::shared_ptr<const VetoModel> veto_model = nullptr;
  // Where set, a stereo pair's pixels are checked by this model beside the hand rule: a pixel
  // that either drops becomes a hole. The bundled one reads tri-sgm's own evidence alone (no
  // network input): on the validation pairs as users run them, EPE / D1 % 1.373 / 6.54 against
  // the rule's 1.392 / 6.64, but on rendered street pairs and KITTI its EPE is higher, so the
  // command line leaves it off by default (docs/training.md, "A learned veto").
  std::shared_ptr<const VetoModel> pair_veto_model = nullptr;

  // A bound of 0 turns the whole step off, the trusted pixels and the veto with it: the
  // network's own output.
  bool enabled() const { return max_difference > 0; }
  bool vetoes() const {
    return enabled() && (veto_difference > 0 || veto_model || pair_veto_model);
  }
  void validate() const;  // throws Error naming the setting
};

// tri-sgm's options for checking a network's disparity of `sample`: both pairs of a triple at
// `ratio`, the wide pair of a stereo pair; over the network's range `maxdisp` (what `--method
// tri-sgm` searches beside it), held below the image's width. (A range cut to just above the
// network's largest estimate changed tri-sgm's holes: with kBounded, Lampshade2's EPE 0.83 ->
// 0.94 px, docs/training.md.)
TriSgmOptions agreement_matcher_options(const Sample& sample, int maxdisp, double ratio,
                                        int threads);

// The agreement `sample` takes: a stereo pair's without the veto model, which was trained on
// triples and on pairs did no better than the hand rule (docs/training.md, "A learned veto"),
// a triple's without the pairs' model.
MatcherAgreement agreement_for(const Sample& sample, MatcherAgreement agreement);

// `network` (CV_32FC1) with `matcher`'s value where that is valid (> 0), not vetoed, and within
// the bound or of a `confidence` (CV_32FC1; needed with trust_confidence > 0 or the veto) that
// reaches trust_confidence; the matcher's holes, the vetoed pixels among them, as `holes` says
// (with the step enabled). `network_confidence` (CV_32FC1) is needed with the veto, the Left
// view `left` (CV_32FC3) with the veto model.
cv::Mat take_agreeing(const cv::Mat& network, const cv::Mat& matcher,
                      const MatcherAgreement& agreement, const cv::Mat& confidence = {},
                      const cv::Mat& network_confidence = {}, const cv::Mat& left = {});

// Both: tri-sgm on the sample's views over [0, maxdisp), then take_agreeing with
// agreement_for(sample, agreement).
cv::Mat agree_with_matcher(const Sample& sample, const cv::Mat& network, int maxdisp, double ratio,
                           const MatcherAgreement& agreement, int threads,
                           const cv::Mat& network_confidence = {});

}  // namespace tristereo
