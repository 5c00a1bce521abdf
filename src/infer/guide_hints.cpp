#include "infer/guide_hints.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "data/disparity_io.h"
#include "data/proxy_labels.h"
#include "infer/sample_matcher.h"

namespace tristereo {

void HintOptions::validate() const {
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    throw Error(
        fmt::format("hints: the minimum confidence must be in [0, 1], got {}", min_confidence));
  }
}

std::optional<HintSource> named_hint_source(const std::string& name) {
  if (name == "none") return HintSource::kNone;
  if (name == "tri-sgm") return HintSource::kTriSgm;
  if (name == "auto") return HintSource::kTriSgm;  // what the bundled weights were trained with
  return std::nullopt;
}

HintSource parse_hint_source(const std::string& name) {
  if (const std::optional<HintSource> source = named_hint_source(name)) return *source;
  throw Error("hints: unknown source '" + name + "' (tri-sgm, none, or a disparity file)");
}

std::string hint_source_name(HintSource source) {
  switch (source) {
    case HintSource::kNone:
      return "none";
    case HintSource::kTriSgm:
      return "tri-sgm";
    case HintSource::kSample:
      return "file";
  }
  return "?";
}

cv::Mat tri_sgm_hints(const Sample& sample, double ratio, int maxdisp, double min_confidence,
                      int threads, TriSgmResult* full) {
  // tri-sgm as the proxy labels run it, with its default P1 and uniqueness.
  ProxyLabelOptions o;
  o.min_confidence = min_confidence;
  o.maxdisp = maxdisp;
  o.ratio = ratio;
  o.threads = threads;
  TriSgmResult r = tri_sgm_on(sample, o.matcher_options(sample.binocular));
  cv::Mat hints = confident_pixels(r, min_confidence).value;
  if (full) *full = std::move(r);
  return hints;
}

cv::Mat read_hints(const std::string& path, cv::Size size) {
  const DisparityMap m = read_disparity(path);
  if (m.value.size() != size) {
    throw Error(fmt::format("{}: hints of {}x{} for a Left view of {}x{}", path, m.value.cols,
                            m.value.rows, size.width, size.height));
  }
  cv::Mat hints = cv::Mat::zeros(size, CV_32F);
  m.value.copyTo(hints, m.valid);
  return hints;
}

cv::Mat scale_hints(const cv::Mat& hints, double scale, cv::Size size) {
  CV_Assert(hints.type() == CV_32FC1);
  cv::Mat out;
  cv::resize(hints, out, size, 0, 0, cv::INTER_NEAREST);
  return out * scale;
}

}  // namespace tristereo
