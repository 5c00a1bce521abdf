#include "infer/matcher_agreement.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"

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
}

TriSgmOptions agreement_matcher_options(const Sample& sample, const cv::Mat& network, double ratio,
                                        const MatcherAgreement& agreement, int threads) {
  double largest = 0;
  cv::minMaxLoc(network, nullptr, &largest);
  TriSgmOptions o;
  // Disparities the network could agree with, no more: the cost volume grows with the range.
  const int needed = static_cast<int>(std::ceil(largest + agreement.max_difference)) + 1;
  o.maxdisp = std::clamp((needed + 15) / 16 * 16, 16, 1024);
  o.ratio = ratio;
  o.views = sample.binocular ? TriSgmViews::kWide : TriSgmViews::kBoth;
  o.threads = threads;
  return o;
}

cv::Mat take_agreeing(const cv::Mat& network, const cv::Mat& matcher,
                      const MatcherAgreement& agreement, const cv::Mat& confidence) {
  agreement.validate();
  CV_Assert(network.type() == CV_32FC1 && matcher.type() == CV_32FC1 &&
            network.size() == matcher.size());
  // A bound of 0 copies only values equal to the network's: the network's output as it is.
  cv::Mat out = network.clone();
  cv::Mat difference;
  cv::absdiff(network, matcher, difference);
  cv::Mat take = (matcher > 0) & (difference <= agreement.max_difference);
  if (agreement.enabled() && agreement.trust_confidence > 0) {
    CV_Assert(confidence.type() == CV_32FC1 && confidence.size() == matcher.size());
    take |= (matcher > 0) & (confidence >= agreement.trust_confidence);
  }
  matcher.copyTo(out, take);
  return out;
}

cv::Mat agree_with_matcher(const Sample& sample, const cv::Mat& network, double ratio,
                           const MatcherAgreement& agreement, int threads) {
  agreement.validate();
  if (!agreement.enabled()) return network.clone();
  const TriSgmOptions o = agreement_matcher_options(sample, network, ratio, agreement, threads);
  const TriSgmResult r = tri_sgm(sample.left, sample.narrow_view(), sample.right, o);
  return take_agreeing(network, r.disparity, agreement, r.confidence);
}

}  // namespace tristereo
