#include "infer/matcher_agreement.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "classical/hole_fill.h"
#include "core/error.h"
#include "infer/sample_matcher.h"

namespace tristereo {

void MatcherAgreement::validate() const {
  if (!(max_difference >= 0 && max_difference <= kMaxDifference)) {
    throw Error(fmt::format("matcher agreement: the bound must be in [0, {}] px (0: off), got {}",
                            kMaxDifference, max_difference));
  }
  if (!(trust_confidence >= 0 && trust_confidence <= 1)) {
    throw Error(
        fmt::format("matcher agreement: the trusted confidence must be in [0, 1] (0: off), "
                    "got {}",
                    trust_confidence));
  }
  if (!(veto_difference >= 0 && veto_difference <= kMaxVeto)) {
    throw Error(
        fmt::format("matcher agreement: the veto's difference must be in [0, {}] px (0: "
                    "off), got {}",
                    kMaxVeto, veto_difference));
  }
  if (!(veto_confidence > 0 && veto_confidence <= 1)) {
    throw Error(fmt::format("matcher agreement: the veto's confidence must be in (0, 1], got {}",
                            veto_confidence));
  }
}

MatcherHoles parse_matcher_holes(const std::string& name) {
  for (const MatcherHoles holes : kMatcherHoles) {
    if (matcher_holes_name(holes) == name) return holes;
  }
  throw Error("--matcher-holes '" + name + "': expected network, bounded or background");
}

std::string matcher_holes_name(MatcherHoles holes) {
  switch (holes) {
    case MatcherHoles::kNetwork:
      return "network";
    case MatcherHoles::kBounded:
      return "bounded";
    case MatcherHoles::kBackground:
      return "background";
  }
  return "?";
}

namespace {

// MatcherHoles::kBounded on `out` (the network's values in the matcher's holes), row by row.
void bound_holes(const cv::Mat& matcher, double bound, cv::Mat& out) {
  std::vector<float> right(static_cast<size_t>(matcher.cols));
  for (int y = 0; y < matcher.rows; ++y) {
    const float* m = matcher.ptr<float>(y);
    float* o = out.ptr<float>(y);
    float next = 0;  // the nearest kept value to the right (0: none)
    for (int x = matcher.cols - 1; x >= 0; --x) {
      if (m[x] > 0) next = m[x];
      right[static_cast<size_t>(x)] = next;
    }
    float last = 0;  // to the left
    for (int x = 0; x < matcher.cols; ++x) {
      if (m[x] > 0) {
        last = m[x];
        continue;
      }
      const float r = right[static_cast<size_t>(x)] > 0 ? right[static_cast<size_t>(x)] : last;
      if (r <= 0) continue;  // no kept value in the row: the network's
      const float l = last;
      // The row's start (no kept value to its left) lies outside the Right view: an occlusion,
      // which tri-sgm's fill gives its right neighbour's value.
      if (l <= 0) {
        o[x] = r;
        continue;
      }
      const bool occlusion = r > l + bound;
      const bool inside = o[x] >= std::min(l, r) - bound && o[x] <= std::max(l, r) + bound;
      if (occlusion || !inside) o[x] = l;
    }
  }
}

// `matcher` without the pixels the network vetoes (the model where there is one, else the rule
// of MatcherAgreement::veto_difference, and beside the rule the pairs' model where there is
// one); `difference` is |network - matcher|.
cv::Mat without_vetoed(const cv::Mat& matcher, const cv::Mat& difference, const cv::Mat& confidence,
                       const cv::Mat& network_confidence, const cv::Mat& network,
                       const cv::Mat& left, const MatcherAgreement& a) {
  if (confidence.size() != matcher.size() || network_confidence.size() != matcher.size() ||
      confidence.type() != CV_32FC1 || network_confidence.type() != CV_32FC1) {
    throw Error(
        "matcher agreement: the veto needs the confidences of tri-sgm and of the network, of the "
        "disparity's size");
  }
  if ((a.veto_model || a.pair_veto_model) &&
      (left.size() != matcher.size() || left.type() != CV_32FC3)) {
    throw Error("matcher agreement: the veto model needs the Left view, of the disparity's size");
  }
  if (a.veto_model) {
    return without_learned_vetoed(*a.veto_model, left, matcher, confidence, network,
                                  network_confidence);
  }
  cv::Mat vetoed = cv::Mat::zeros(matcher.size(), CV_8UC1);
  if (a.veto_difference > 0) {  // 0: the rule off
    vetoed = (matcher > 0) & (difference > a.veto_difference) &
             (network_confidence >= a.veto_confidence) & (confidence < a.veto_confidence);
  }
  if (a.pair_veto_model) {
    vetoed |=
        learned_vetoed(*a.pair_veto_model, left, matcher, confidence, network, network_confidence);
  }
  cv::Mat out = matcher.clone();
  out.setTo(0, vetoed);
  return out;
}

}  // namespace

TriSgmOptions agreement_matcher_options(const Sample& sample, int maxdisp, double ratio,
                                        int threads) {
  TriSgmOptions o;
  const int below_width = std::max(16, (sample.left.cols - 1) / 16 * 16);
  o.maxdisp = std::clamp((maxdisp + 15) / 16 * 16, 16, std::min(1024, below_width));
  o.ratio = ratio;
  o.views = sample.binocular ? TriSgmViews::kWide : TriSgmViews::kBoth;
  o.threads = threads;
  return o;
}

cv::Mat take_agreeing(const cv::Mat& network, const cv::Mat& matcher_in,
                      const MatcherAgreement& agreement, const cv::Mat& confidence,
                      const cv::Mat& network_confidence, const cv::Mat& left) {
  agreement.validate();
  CV_Assert(network.type() == CV_32FC1 && matcher_in.type() == CV_32FC1 &&
            network.size() == matcher_in.size());
  // One difference serves the veto and the bound: a vetoed pixel is a hole, which the bound skips.
  cv::Mat difference;
  cv::absdiff(network, matcher_in, difference);
  const cv::Mat matcher = agreement.vetoes()
                              ? without_vetoed(matcher_in, difference, confidence,
                                               network_confidence, network, left, agreement)
                              : matcher_in;
  // A bound of 0 copies only values equal to the network's: the network's output as it is.
  cv::Mat out = network.clone();
  cv::Mat take = (matcher > 0) & (difference <= agreement.max_difference);
  if (agreement.enabled() && agreement.trust_confidence > 0) {
    CV_Assert(confidence.type() == CV_32FC1 && confidence.size() == matcher.size());
    take |= (matcher > 0) & (confidence >= agreement.trust_confidence);
  }
  matcher.copyTo(out, take);
  if (!agreement.enabled()) return out;
  if (agreement.holes == MatcherHoles::kBounded)
    bound_holes(matcher, agreement.max_difference, out);
  if (agreement.holes == MatcherHoles::kBackground) {
    cv::Mat filled = matcher.clone();
    fill_holes_with_background(filled);
    filled.copyTo(out, (matcher <= 0) & (filled > 0));  // rows without kept values: the network's
  }
  return out;
}

MatcherAgreement agreement_for(const Sample& sample, MatcherAgreement agreement) {
  (sample.binocular ? agreement.veto_model : agreement.pair_veto_model).reset();
  return agreement;
}

cv::Mat agree_with_matcher(const Sample& sample, const cv::Mat& network, int maxdisp, double ratio,
                           const MatcherAgreement& agreement, int threads,
                           const cv::Mat& network_confidence) {
  agreement.validate();
  if (!agreement.enabled()) return network.clone();
  const TriSgmOptions o = agreement_matcher_options(sample, maxdisp, ratio, threads);
  const TriSgmResult r = tri_sgm_on(sample, o);
  return take_agreeing(network, r.disparity, agreement_for(sample, agreement), r.confidence,
                       network_confidence, sample.left);
}

}  // namespace tristereo
